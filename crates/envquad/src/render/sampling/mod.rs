//! Sampling math for the renderer, independent of images and rays: Owen-scrambled Sobol
//! points (`sobol.rs`), warps to the disc and hemisphere (`warp.rs`), piecewise-constant
//! distributions (`distribution.rs`).

mod distribution;
mod sobol;
mod warp;

pub use distribution::{GridSample, PiecewiseConstant1D, PiecewiseConstant2D};
pub use sobol::{hash_combine, nested_uniform_scramble, owen_point_from_reversed, sobol_reversed_u32, sobol_u32, OwenSobol, SOBOL_DIMENSIONS};
pub use warp::{cosine_hemisphere_pdf, sin_cos_2pi, square_to_concentric_disc, square_to_cosine_hemisphere, uniform_cap_by_rejection};
