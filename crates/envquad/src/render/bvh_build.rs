//! A binary BVH over triangle boxes by top-down binned SAH, in `O(n log n)` for any input,
//! handed to obvhs for its conversion to a compressed wide BVH (`bvh2_to_cwbvh`).
//!
//! obvhs 0.4's only builder, PLOC (Meister & Bittner, "Parallel Locally-Ordered Clustering
//! for Bounding Volume Hierarchy Construction", IEEE TVCG 2018), merges a pair of clusters
//! only when each is the other's cheapest neighbour. Where the costs tie — copies of one
//! triangle, equal triangles in a row, the slivers of one fanned polygon — neighbours point
//! the same way, about one pair merges per pass, and the build takes `O(n²)`: 30 000 copies
//! of a triangle took 27 s. Top-down splitting always halves its work somewhere.
//!
//! - Each node's primitives are split by the surface area heuristic evaluated at the
//!   boundaries of [`BINS`] equal bins of their centroids along the widest centroid axis
//!   (I. Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE
//!   Symposium on Interactive Ray Tracing 2007): `O(k)` per node of `k` primitives.
//! - Where the centroids coincide (no axis to bin) the node is cut at its middle index, and
//!   below [`SAH_MAX_DEPTH`] every node is cut at the median centroid, so the depth is at most
//!   `SAH_MAX_DEPTH + log2 n` and the total work `O(n log n)` whatever the SAH chooses.
//! - One primitive per leaf (obvhs's wide conversion packs up to three per wide leaf); the
//!   nodes are laid out as obvhs's builder lays them out: root at 0, children in adjacent
//!   pairs after their parent.

use obvhs::aabb::Aabb;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::Bvh2;

/// Centroid bins per split.
pub const BINS: usize = 16;
/// Depth below which nodes are cut at the median instead of by the SAH.
pub const SAH_MAX_DEPTH: usize = 48;
/// Ranges at least this large build their two halves in parallel.
const PARALLEL_MIN: usize = 8192;

/// How much work a build did: every primitive's box is visited once per level it sits at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildWork {
    /// Σ over inner nodes of their primitive count.
    pub primitive_visits: u64,
    /// The deepest leaf's depth (root = 0).
    pub max_depth: usize,
}

impl BuildWork {
    fn add(self, o: BuildWork) -> BuildWork {
        BuildWork { primitive_visits: self.primitive_visits + o.primitive_visits, max_depth: self.max_depth.max(o.max_depth) }
    }
}

/// A primitive's box with its input index: the build permutes these in place, so that every
/// pass over a node's primitives reads memory in order.
#[derive(Clone, Copy)]
struct Item {
    aabb: Aabb,
    index: u32,
}

impl Item {
    #[inline]
    fn centroid(&self, axis: usize) -> f32 {
        0.5 * (self.aabb.min[axis] + self.aabb.max[axis])
    }
}

/// The binary BVH over `boxes` (one leaf per box; `primitive_indices` maps leaves to input
/// indices), and the work it took. `boxes` must be finite.
pub fn build_bvh2(boxes: &[Aabb]) -> (Bvh2, BuildWork) {
    let n = boxes.len();
    let mut bvh = Bvh2 { children_are_ordered_after_parents: true, ..Bvh2::default() };
    if n == 0 {
        return (bvh, BuildWork::default());
    }
    let mut items: Vec<Item> = boxes.iter().enumerate().map(|(i, &aabb)| Item { aabb, index: i as u32 }).collect();
    let mut nodes = vec![Bvh2Node::default(); 2 * n - 1];
    let (root, work) = build(&mut nodes[1..], 1, &mut items, 0, 0);
    nodes[0] = root;
    bvh.nodes = nodes;
    bvh.primitive_indices = items.iter().map(|it| it.index).collect();
    bvh.max_depth = bvh.max_depth.max(work.max_depth + 1);
    (bvh, work)
}

/// The node over `items` (whose first entry becomes `primitive_indices[start]`); its
/// descendants go to `slots`, whose first entry is node `base`.
fn build(slots: &mut [Bvh2Node], base: usize, items: &mut [Item], start: usize, depth: usize) -> (Bvh2Node, BuildWork) {
    let k = items.len();
    let mut bounds = Aabb::empty();
    let mut cbounds = Aabb::empty();
    for it in items.iter() {
        bounds = bounds.union(&it.aabb);
        cbounds.extend(it.aabb.center());
    }
    if k == 1 {
        return (Bvh2Node::new(bounds, 1, start as u32), BuildWork { primitive_visits: 0, max_depth: depth });
    }
    let mid = split(items, &cbounds, depth);
    debug_assert!(0 < mid && mid < k);
    let (pair, rest) = slots.split_at_mut(2);
    let (left_slots, right_slots) = rest.split_at_mut(2 * mid - 2);
    let (left_items, right_items) = items.split_at_mut(mid);
    let (lb, rb) = (base + 2, base + 2 + 2 * mid - 2);
    let ((left, lw), (right, rw)) = if k >= PARALLEL_MIN {
        rayon::join(|| build(left_slots, lb, left_items, start, depth + 1), || build(right_slots, rb, right_items, start + mid, depth + 1))
    } else {
        (build(left_slots, lb, left_items, start, depth + 1), build(right_slots, rb, right_items, start + mid, depth + 1))
    };
    pair[0] = left;
    pair[1] = right;
    let here = BuildWork { primitive_visits: k as u64, max_depth: depth };
    (Bvh2Node::new(bounds, 0, base as u32), here.add(lw).add(rw))
}

/// Reorders `items` and returns the split point: the left child takes `items[..mid]`.
fn split(items: &mut [Item], cbounds: &Aabb, depth: usize) -> usize {
    let k = items.len();
    let extent = cbounds.diagonal();
    let axis = cbounds.largest_axis();
    let (lo, width) = (cbounds.min[axis], extent[axis]);
    if !(width > 0.0) {
        // Every centroid at one point: any cut is as good; the middle keeps the depth log n.
        return k / 2;
    }
    let median = |items: &mut [Item]| {
        items.select_nth_unstable_by(k / 2, |a, b| a.centroid(axis).total_cmp(&b.centroid(axis)));
        k / 2
    };
    if depth >= SAH_MAX_DEPTH {
        return median(items);
    }
    let scale = BINS as f32 / width;
    let bin = |it: &Item| (((it.centroid(axis) - lo) * scale) as usize).min(BINS - 1);
    let mut counts = [0usize; BINS];
    let mut boxes = [Aabb::empty(); BINS];
    for it in items.iter() {
        let b = bin(it);
        counts[b] += 1;
        boxes[b] = boxes[b].union(&it.aabb);
    }
    // SAH cost of cutting after bin s: area(left) · n_left + area(right) · n_right.
    let mut right_cost = [0.0f32; BINS];
    let (mut acc, mut acc_box) = (0usize, Aabb::empty());
    for s in (1..BINS).rev() {
        acc += counts[s];
        acc_box = acc_box.union(&boxes[s]);
        right_cost[s] = if acc > 0 { acc_box.half_area() * acc as f32 } else { 0.0 };
    }
    let (mut best, mut best_cost) = (0usize, f32::INFINITY);
    let (mut left_n, mut left_box) = (0usize, Aabb::empty());
    for s in 0..BINS - 1 {
        left_n += counts[s];
        left_box = left_box.union(&boxes[s]);
        if left_n == 0 || left_n == k {
            continue;
        }
        let cost = left_box.half_area() * left_n as f32 + right_cost[s + 1];
        if cost < best_cost {
            (best, best_cost) = (s, cost);
        }
    }
    if !best_cost.is_finite() {
        return median(items);
    }
    // Partition in place: bins 0..=best to the left.
    let mut mid = 0;
    for j in 0..k {
        if bin(&items[j]) <= best {
            items.swap(j, mid);
            mid += 1;
        }
    }
    mid
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    fn boxes_of(points: &[[f32; 3]], size: f32) -> Vec<Aabb> {
        points.iter().map(|&p| Aabb::new(Vec3A::from_array(p), Vec3A::from_array(p) + Vec3A::splat(size))).collect()
    }

    /// Every primitive in exactly one leaf, every node's box the union of its children's.
    fn check(bvh: &Bvh2, boxes: &[Aabb]) {
        let mut seen = vec![false; boxes.len()];
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = &bvh.nodes[i];
            if node.prim_count > 0 {
                let p = bvh.primitive_indices[node.first_index as usize] as usize;
                assert!(!seen[p]);
                seen[p] = true;
                assert_eq!(*node.aabb(), boxes[p]);
            } else {
                let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
                assert!(l > i, "children after parents");
                assert_eq!(*node.aabb(), bvh.nodes[l].aabb().union(bvh.nodes[r].aabb()));
                stack.extend([l, r]);
            }
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn ties_and_rows_build_in_n_log_n() {
        let n = 20_000usize;
        let log2 = (n as f64).log2();
        let cases: Vec<(&str, Vec<Aabb>)> = vec![
            ("copies of one box", boxes_of(&vec![[0.0, 0.0, 0.0]; n], 1.0)),
            ("a row along x", boxes_of(&(0..n).map(|i| [i as f32, 0.0, 0.0]).collect::<Vec<_>>(), 1.0)),
            ("exponential spacing", boxes_of(&(0..n).map(|i| [1.001f32.powi(i as i32), 0.0, 0.0]).collect::<Vec<_>>(), 0.0)),
            ("a fan's slivers", (0..n).map(|i| Aabb::new(Vec3A::ZERO, Vec3A::new(1.0, i as f32 / n as f32, 0.0))).collect()),
        ];
        for (what, boxes) in cases {
            let (bvh, work) = build_bvh2(&boxes);
            check(&bvh, &boxes);
            assert!((work.primitive_visits as f64) <= 3.0 * n as f64 * log2, "{what}: {work:?}");
            assert!(work.max_depth <= SAH_MAX_DEPTH + log2.ceil() as usize + 1, "{what}: {work:?}");
        }
        let one = boxes_of(&[[1.0, 2.0, 3.0]], 1.0);
        let (bvh, work) = build_bvh2(&one);
        check(&bvh, &one);
        assert_eq!((bvh.nodes.len(), work.primitive_visits), (1, 0));
    }
}
