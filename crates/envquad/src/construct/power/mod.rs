//! The exact power-diagram engine on the sphere: cells
//! `Ω_i = { x ∈ S² : x·ω_i + ψ_i ≥ x·ω_j + ψ_j ∀ j }` (ties to the lower index) with an
//! offset `ψ_i` per site (`ψ = 0` is the Voronoi diagram of [`super::voronoi`]), and the
//! offsets that give every cell the same energy (semi-discrete optimal transport).
//!
//! - [`diagram`]: per-pixel exact cells over the moment pyramid — a pixel belongs to the
//!   cell that wins at its centre direction, a cell's integrals sum its pixels with their
//!   exact solid angles. A top-down traversal keeps at each node only the sites that can win
//!   somewhere in its bounding cap (Kanungo et al. 2002's filtering algorithm, with power
//!   functions instead of distances); a node left with one site adds its moments in O(1).
//!   Subtrees run in parallel and are summed in a fixed order, so results do not depend on
//!   the thread count. [`pixel_owners`] gives the cell of every pixel.
//! - [`solve`]: the offsets for equal energies, by damped Newton steps on the convex dual
//!   (Kitagawa, Mérigot & Thibert 2019, "Convergence of a Newton algorithm for
//!   semi-discrete optimal transport", JEMS; Lévy 2015), with the Jacobian estimated from
//!   the mass of the pixels near each cell boundary and solved by conjugate gradients.
//!
//! It knows nothing of the methods that use it ([`super::balanced`]).

pub mod diagram;
pub mod solve;

pub use diagram::{band_pixels, pixel_owners, power_cells, BandPixels, PowerCells, PowerSites};
pub use solve::{equal_share, solve_offsets, solve_offsets_halving, water_fill, SolveReport};
