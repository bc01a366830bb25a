//! The exact spherical Voronoi engine: every cell's integrals ∫ L dω, ∫ ‖L‖ ω dω summed over
//! every pixel with its exact solid angle, fast enough for thousands of cells.
//!
//! - [`pyramid`]: the moment pyramid, a quadtree over the pixel grid whose nodes carry the
//!   sums a cell needs ([`PixelField`], [`Moments`]); `latlong_tables` its per-row trigonometry.
//! - [`cell`]: one cell integrated over the pyramid — whole nodes inside the cell, pixels
//!   split by the cell's boundary; `polygon` the cell's spherical polygon by clipping.
//! - `ownership`: which site owns each pixel, kept exact under moves of one site at a time
//!   (`polygon_rows` and `cap_rows` list the pixels a move can touch).
//! - `relax`: Lloyd relaxation on the sphere (Kollig & Keller §3, steps 2–4) — cells,
//!   centroids, decentration, moves — over `site_grid`'s neighbour queries.
//!
//! It knows nothing of the methods that use it ([`crate::construct::kollig_keller`]).

pub(super) mod cap_rows;
pub mod cell;
pub(super) mod latlong_tables;
pub(super) mod ownership;
pub(super) mod polygon;
pub(super) mod polygon_rows;
pub mod pyramid;
pub(super) mod relax;
pub(super) mod site_grid;

pub(crate) use relax::exact_cells;
pub use pyramid::{Moments, PixelField};
