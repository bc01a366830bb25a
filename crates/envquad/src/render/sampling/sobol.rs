//! The Sobol sequence in a few dimensions with hash-based Owen scrambling.
//!
//! Generator matrices come from the Joe–Kuo direction numbers (`new-joe-kuo-6.21201`,
//! S. Joe and F. Y. Kuo 2008); dimension 0 is the van der Corput sequence. Randomisation is
//! B. Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020: a nested uniform
//! (Owen) scramble of each coordinate by a Laine–Karras style hash applied to the
//! bit-reversed value ([`nested_uniform_scramble`]); the index shuffle is not needed here
//! (see [`OwenSobol`]). Owen scrambling keeps the net properties of the sequence: the first `2^m` points of the
//! scrambled dimensions 0 and 1 still put exactly one point in every elementary interval
//! of area `2^-m`.

/// The number of dimensions available.
pub const SOBOL_DIMENSIONS: usize = 5;

/// `(degree s, coefficients a, initial direction numbers m_1..m_s)` of dimensions 1.. of
/// the Joe–Kuo table (dimension 0 is the identity matrix).
const JOE_KUO: [(u32, u32, [u32; 4]); SOBOL_DIMENSIONS - 1] = [
    (1, 0, [1, 0, 0, 0]),
    (2, 1, [1, 3, 0, 0]),
    (3, 1, [1, 3, 1, 0]),
    (3, 2, [1, 1, 1, 0]),
];

/// Generator matrices as 32 column vectors `V_k` (bit 31 most significant).
const fn matrices() -> [[u32; 32]; SOBOL_DIMENSIONS] {
    let mut out = [[0u32; 32]; SOBOL_DIMENSIONS];
    let mut k = 0;
    while k < 32 {
        out[0][k] = 1u32 << (31 - k);
        k += 1;
    }
    let mut d = 1;
    while d < SOBOL_DIMENSIONS {
        let (s, a, init) = JOE_KUO[d - 1];
        let s = s as usize;
        let mut m = [0u64; 33];
        let mut i = 1;
        while i <= 32 {
            if i <= s {
                m[i] = init[i - 1] as u64;
            } else {
                // m_i = 2 a_1 m_{i-1} ⊕ 4 a_2 m_{i-2} ⊕ … ⊕ 2^{s-1} a_{s-1} m_{i-s+1} ⊕ 2^s m_{i-s} ⊕ m_{i-s}
                let mut v = m[i - s] ^ (m[i - s] << s);
                let mut j = 1;
                while j < s {
                    let aj = (a >> (s - 1 - j)) & 1;
                    if aj == 1 {
                        v ^= m[i - j] << j;
                    }
                    j += 1;
                }
                m[i] = v;
            }
            out[d][i - 1] = (m[i] << (32 - i)) as u32;
            i += 1;
        }
        d += 1;
    }
    out
}

#[cfg(test)]
static MATRICES: [[u32; 32]; SOBOL_DIMENSIONS] = matrices();

/// `TABLES[d][b][v]`: the product of dimension `d`'s matrix with byte `v` placed at byte
/// `b` of the index, so a point costs four look-ups instead of a loop over 32 bits.
const fn tables() -> [[[u32; 256]; 4]; SOBOL_DIMENSIONS] {
    let m = matrices();
    let mut t = [[[0u32; 256]; 4]; SOBOL_DIMENSIONS];
    let mut d = 0;
    while d < SOBOL_DIMENSIONS {
        let mut b = 0;
        while b < 4 {
            let mut v = 0;
            while v < 256 {
                let mut x = 0u32;
                let mut k = 0;
                while k < 8 {
                    if (v >> k) & 1 == 1 {
                        x ^= m[d][8 * b + k];
                    }
                    k += 1;
                }
                t[d][b][v] = x;
                v += 1;
            }
            b += 1;
        }
        d += 1;
    }
    t
}

static TABLES: [[[u32; 256]; 4]; SOBOL_DIMENSIONS] = tables();

/// [`TABLES`] with every entry bit-reversed, for [`sobol_reversed_u32`].
const fn reversed_tables() -> [[[u32; 256]; 4]; SOBOL_DIMENSIONS] {
    let mut t = tables();
    let mut d = 0;
    while d < SOBOL_DIMENSIONS {
        let mut b = 0;
        while b < 4 {
            let mut v = 0;
            while v < 256 {
                t[d][b][v] = t[d][b][v].reverse_bits();
                v += 1;
            }
            b += 1;
        }
        d += 1;
    }
    t
}

static REVERSED_TABLES: [[[u32; 256]; 4]; SOBOL_DIMENSIONS] = reversed_tables();

/// `sobol_u32(index, dim).reverse_bits()` directly: the least significant bit first, the
/// order the Owen scramble works in (Burley 2020, §4).
#[inline]
pub fn sobol_reversed_u32(index: u32, dim: usize) -> u32 {
    if dim == 0 {
        return index;
    }
    let t = &REVERSED_TABLES[dim];
    let b = index.to_le_bytes();
    t[0][b[0] as usize] ^ t[1][b[1] as usize] ^ t[2][b[2] as usize] ^ t[3][b[3] as usize]
}

/// Coordinate `dim` of Sobol point `index`, as a 32-bit fixed-point fraction
/// (`value / 2^32` in `[0, 1)`). Panics for `dim ≥ SOBOL_DIMENSIONS`.
#[inline]
pub fn sobol_u32(index: u32, dim: usize) -> u32 {
    if dim == 0 {
        return index.reverse_bits();
    }
    let t = &TABLES[dim];
    let b = index.to_le_bytes();
    t[0][b[0] as usize] ^ t[1][b[1] as usize] ^ t[2][b[2] as usize] ^ t[3][b[3] as usize]
}

/// [`sobol_u32`] by the definition: the XOR of the matrix columns of the index's set bits.
#[cfg(test)]
fn sobol_u32_reference(index: u32, dim: usize) -> u32 {
    let m = &MATRICES[dim];
    (0..32).filter(|k| index >> k & 1 == 1).fold(0, |x, k| x ^ m[k])
}

/// The Laine–Karras permutation as given by Burley (2020, listing 2): a hash in which each
/// output bit depends only on the same and lower input bits.
#[inline]
fn laine_karras_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Nested uniform (Owen) scrambling of a 32-bit fraction: each bit is flipped by a hash of
/// the seed and all more significant bits (Burley 2020, listing 3).
#[inline]
pub fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
}

/// Mixes a seed with a value (splitmix64 finaliser, truncated).
#[inline]
pub fn hash_combine(seed: u32, v: u32) -> u32 {
    (crate::random::splitmix64(((seed as u64) << 32) | v as u64) >> 32) as u32
}

/// An Owen-scrambled Sobol sequence for one seed (Burley 2020): each coordinate of Sobol
/// point `i` scrambled with its own seed. Burley's index shuffle (listing 4) is left out:
/// the renderer sums all `S` points of an eye ray, so their order does not matter, and each
/// eye ray has its own scramble.
#[derive(Clone, Copy, Debug)]
pub struct OwenSobol {
    dim_seeds: [u32; SOBOL_DIMENSIONS],
}

impl OwenSobol {
    /// The randomisation for `seed`.
    #[inline]
    pub fn new(seed: u32) -> Self {
        let mut dim_seeds = [0; SOBOL_DIMENSIONS];
        for (d, s) in dim_seeds.iter_mut().enumerate() {
            *s = hash_combine(seed, d as u32);
        }
        OwenSobol { dim_seeds }
    }
    /// Coordinates `0..N` of point `index` in `[0, 1)` (`N ≤ SOBOL_DIMENSIONS`).
    #[inline]
    pub fn point<const N: usize>(&self, index: u32) -> [f64; N] {
        let mut out = [0.0; N];
        for (d, o) in out.iter_mut().enumerate() {
            // nested_uniform_scramble(sobol_u32(i, d)) with one bit reversal instead of two.
            let x = laine_karras_permutation(sobol_reversed_u32(index, d), self.dim_seeds[d]).reverse_bits();
            *o = x as f64 * (1.0 / 4_294_967_296.0);
        }
        out
    }
}

/// Coordinates `0..N` scrambled with `seed` exactly as `OwenSobol::new(seed).point::<N>(i)`
/// does, from `reversed[d] = sobol_reversed_u32(i, d)`: for many scrambles of the points of
/// one index (one per cell of a rule, say), the unscrambled coordinates are computed once.
#[inline]
pub fn owen_point_from_reversed<const N: usize>(reversed: &[u32; N], seed: u32) -> [f64; N] {
    let mut out = [0.0; N];
    for (d, o) in out.iter_mut().enumerate() {
        let x = laine_karras_permutation(reversed[d], hash_combine(seed, d as u32)).reverse_bits();
        *o = x as f64 * (1.0 / 4_294_967_296.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_from_reversed_coordinates_are_the_sequences() {
        for seed in [0u32, 1, 0xdead_beef, 12345] {
            let seq = OwenSobol::new(seed);
            for i in 0..300u32 {
                let r = [sobol_reversed_u32(i, 0), sobol_reversed_u32(i, 1), sobol_reversed_u32(i, 2)];
                assert_eq!(owen_point_from_reversed(&r, seed), seq.point::<3>(i));
            }
        }
    }

    /// True when the first `2^m` points put one point in each `2^a × 2^(m−a)` box, all a.
    fn is_net(pts: &[(u32, u32)], m: u32) -> bool {
        (0..=m).all(|a| {
            let mut seen = vec![false; 1 << m];
            pts.iter().all(|&(x, y)| {
                let cell = (((x as u64) >> (32 - a)) << (m - a)) | ((y as u64) >> (32 - (m - a)));
                !std::mem::replace(&mut seen[cell as usize], true)
            })
        })
    }

    #[test]
    fn tables_match_the_definition() {
        let mut r = crate::random::Pcg32::new(5, 5);
        for d in 0..SOBOL_DIMENSIONS {
            for i in (0..300).chain((0..300).map(|_| r.next_u32())) {
                assert_eq!(sobol_u32(i, d), if d == 0 { i.reverse_bits() } else { sobol_u32_reference(i, d) }, "dim {d} index {i}");
                assert_eq!(sobol_reversed_u32(i, d), sobol_u32(i, d).reverse_bits());
            }
        }
        assert_eq!(sobol_u32_reference(12345, 0), 12345u32.reverse_bits());
    }

    #[test]
    fn known_values_and_1d_stratification() {
        let v: Vec<f64> = (0..8).map(|i| sobol_u32(i, 1) as f64 / 4294967296.0).collect();
        assert_eq!(v, vec![0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875]);
        // Dimension 2 (x² + x + 1, m = 1, 3): m_3 = 2·3 ⊕ 4·1 ⊕ 1 = 3, so point 4 is 3/8.
        let v: Vec<f64> = (0..5).map(|i| sobol_u32(i, 2) as f64 / 4294967296.0).collect();
        assert_eq!(v, vec![0.0, 0.5, 0.75, 0.25, 0.375]);
        for d in 0..SOBOL_DIMENSIONS {
            for start in [0u32, 64, 4096] {
                let mut seen = [false; 64];
                for i in start..start + 64 {
                    let cell = (sobol_u32(i, d) >> 26) as usize;
                    assert!(!seen[cell], "dim {d}: block at {start} not stratified");
                    seen[cell] = true;
                }
            }
        }
    }

    #[test]
    fn scrambled_point_is_nested_uniform_scramble_of_sobol() {
        let o = OwenSobol::new(77);
        for i in 0..100 {
            let p = o.point::<2>(i);
            for d in 0..2 {
                let want = nested_uniform_scramble(sobol_u32(i, d), hash_combine(77, d as u32)) as f64 / 4294967296.0;
                assert_eq!(p[d], want);
            }
        }
    }

    #[test]
    fn dims_0_1_are_nets_before_and_after_scrambling() {
        for m in [4u32, 7] {
            let n = 1u32 << m;
            let raw: Vec<(u32, u32)> = (0..n).map(|i| (sobol_u32(i, 0), sobol_u32(i, 1))).collect();
            assert!(is_net(&raw, m), "raw m={m}");
            for seed in [1u32, 0xdead_beef, 12345] {
                let s = OwenSobol::new(seed);
                let pts: Vec<(u32, u32)> = (0..n)
                    .map(|i| {
                        let p = s.point::<2>(i);
                        ((p[0] * 4294967296.0) as u32, (p[1] * 4294967296.0) as u32)
                    })
                    .collect();
                assert!(is_net(&pts, m), "scrambled m={m} seed {seed}");
                assert_ne!(pts, raw);
            }
        }
    }

    #[test]
    fn scrambled_mean_is_unbiased() {
        // Average over many seeds of the mean of 8 points is 1/2 in each dimension.
        let mut acc = [0.0; 2];
        let seeds = 4000;
        for s in 0..seeds {
            let o = OwenSobol::new(hash_combine(7, s));
            for i in 0..8 {
                let p = o.point::<2>(i);
                acc[0] += p[0];
                acc[1] += p[1];
            }
        }
        for a in acc {
            let mean = a / (seeds as f64 * 8.0);
            assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
        }
    }
}
