//! The paper's construction methods (Kollig & Keller 2002), on the exact Voronoi engine
//! ([`crate::construct::voronoi`]):
//!
//! - [`lloyd`]: §3, first algorithm — random directions, Lloyd relaxation until the largest
//!   decentration is below θ_T; max weight decays only like O(N^{-1/2}) (Figure 3).
//! - [`incremental`]: §3, second algorithm — one direction, relax, split the heaviest cell,
//!   relax, … until N; nearly equal weights, max weight like O(N^{-1}). The default method.
//! - [`interleaved`]: §4.2 — M rules of N directions relaxed jointly, so that each rule and
//!   their composite of M·N directions are good rules; one rule per eye ray turns banding into noise.
//!
//! Helpers of the incremental scheme only: [`steering_levels`] (halvings of the map that
//! steer its early insertions) and `max_tree` (the heaviest light in O(1)).

pub mod incremental;
pub mod interleaved;
pub mod lloyd;
mod max_tree;
pub mod steering_levels;
