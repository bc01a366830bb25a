//! A tournament tree over `f64` keys: the largest key in O(1), a changed key in O(log n).
//!
//! The incremental scheme asks after every insertion for the heaviest light, the heaviest
//! light it may split and the largest decentration. Scanning every cell for them costs O(n)
//! an insertion, O(N²) a build, although an insertion changes a few dozen cells; the
//! tree updates only those ([`crate::construct::kollig_keller::incremental`]'s `Leaders`).

use std::cmp::Ordering;

/// Keys `0..len()`; the winner is the largest by [`f64::total_cmp`], the lower index among
/// equal keys (the order of `Iterator::max_by` with ties broken towards the lower index).
#[derive(Clone, Debug)]
pub(crate) struct MaxTree {
    keys: Vec<f64>,
    /// Number of leaves: a power of two, at least `keys.len()`.
    leaves: usize,
    /// `win[node]`: the index of the winning key below `node` (`NONE` for an empty subtree);
    /// node 1 is the root, the children of node `p` are `2p` and `2p + 1`, leaf `i` is node
    /// `leaves + i`.
    win: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl MaxTree {
    pub fn new(keys: Vec<f64>) -> Self {
        let leaves = keys.len().max(1).next_power_of_two();
        let mut t = MaxTree { keys, leaves, win: vec![NONE; 2 * leaves] };
        for i in 0..t.keys.len() {
            t.win[leaves + i] = i as u32;
        }
        for p in (1..leaves).rev() {
            t.win[p] = t.better(t.win[2 * p], t.win[2 * p + 1]);
        }
        t
    }

    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Appends a key (index `len()`).
    pub fn push(&mut self, key: f64) {
        if self.keys.len() == self.leaves {
            let mut keys = std::mem::take(&mut self.keys);
            keys.push(key);
            *self = MaxTree::new(keys);
        } else {
            self.keys.push(key);
            self.set(self.keys.len() - 1, key);
        }
    }

    pub fn set(&mut self, i: usize, key: f64) {
        if self.keys[i].to_bits() == key.to_bits() && self.win[self.leaves + i] == i as u32 {
            return;
        }
        self.keys[i] = key;
        let mut node = self.leaves + i;
        self.win[node] = i as u32;
        while node > 1 {
            node /= 2;
            let w = self.better(self.win[2 * node], self.win[2 * node + 1]);
            if self.win[node] == w && w != i as u32 {
                // The winner above does not change (it was not `i` and still wins).
                break;
            }
            self.win[node] = w;
        }
    }

    pub fn key(&self, i: usize) -> f64 {
        self.keys[i]
    }

    /// The winning index and its key; `None` without keys.
    pub fn max(&self) -> Option<(usize, f64)> {
        let w = self.win[1];
        (w != NONE).then(|| (w as usize, self.keys[w as usize]))
    }

    fn better(&self, a: u32, b: u32) -> u32 {
        match (a, b) {
            (NONE, _) => b,
            (_, NONE) => a,
            _ => match self.keys[a as usize].total_cmp(&self.keys[b as usize]) {
                Ordering::Greater => a,
                Ordering::Less => b,
                Ordering::Equal => a.min(b),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brute-force winner: the largest key, the lower index among equal ones.
    fn scan(keys: &[f64]) -> Option<(usize, f64)> {
        (0..keys.len()).max_by(|&a, &b| keys[a].total_cmp(&keys[b]).then(b.cmp(&a))).map(|i| (i, keys[i]))
    }

    #[test]
    fn follows_every_change_like_a_scan() {
        assert_eq!(MaxTree::new(Vec::new()).max(), None);
        // A small integer range, so that ties are frequent; NEG_INFINITY and 0 as the
        // incremental scheme uses them.
        let mut state = 12345u64;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        let value = |r: usize| match r % 9 {
            0 => f64::NEG_INFINITY,
            1 => 0.0,
            v => v as f64 * 0.5,
        };
        let mut keys: Vec<f64> = Vec::new();
        let mut tree = MaxTree::new(Vec::new());
        for step in 0..4000 {
            if keys.is_empty() || next() % 4 == 0 {
                let k = value(next());
                keys.push(k);
                tree.push(k);
            } else {
                let i = next() % keys.len();
                let k = value(next());
                keys[i] = k;
                tree.set(i, k);
            }
            assert_eq!(tree.len(), keys.len());
            assert_eq!(tree.max(), scan(&keys), "step {step}, keys {keys:?}");
        }
        // Rebuilt from scratch, the same winner.
        assert_eq!(MaxTree::new(keys.clone()).max(), scan(&keys));
    }
}
