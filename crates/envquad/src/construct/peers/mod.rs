//! The peers: classic light-probe samplers that cut the lat-long image into rectangles
//! instead of Voronoi cells, each light carrying the exact integral of its rectangle
//! (exact per-pixel solid angles), for comparison through the same interface (`envquad compare`).
//!
//! - [`median_cut`]: P. Debevec, "A Median Cut Algorithm for Light Probe Sampling" (2005).
//! - [`variance_min`]: K. Viriyothai and P. Debevec, "Variance Minimization Light Probe
//!   Sampling" (2009).
//! - [`regions`]: the driver both share; `sat`: summed-area tables (Crow 1984).

pub mod median_cut;
pub mod regions;
pub(super) mod sat;
pub mod variance_min;
