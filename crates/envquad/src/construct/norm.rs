//! The norm ‖·‖ of RGB radiance used for mass centroids and for "the heaviest light".

use crate::image::luminance_f64;

/// How an RGB value is turned into the scalar mass of Kollig & Keller's centroid
/// (`‖L_hdr(ω)‖` in §2) and the scalar weight `‖B_i‖` that picks the cell to split (§3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Norm {
    /// Rec. 709 relative luminance `0.2126 R + 0.7152 G + 0.0722 B` (default).
    #[default]
    Luminance,
    /// `(R + G + B) / 3`.
    Average,
    /// `max(R, G, B)`.
    Max,
}

impl Norm {
    /// Name for the command line and rule files.
    pub fn name(self) -> &'static str {
        match self {
            Norm::Luminance => "luminance",
            Norm::Average => "average",
            Norm::Max => "max",
        }
    }
    /// Parses [`Norm::name`].
    pub fn parse(s: &str) -> Option<Norm> {
        [Norm::Luminance, Norm::Average, Norm::Max].into_iter().find(|n| n.name() == s)
    }
    /// ‖rgb‖.
    #[inline]
    pub fn of(self, rgb: [f64; 3]) -> f64 {
        match self {
            Norm::Luminance => luminance_f64(rgb),
            Norm::Average => (rgb[0] + rgb[1] + rgb[2]) / 3.0,
            Norm::Max => rgb[0].max(rgb[1]).max(rgb[2]),
        }
    }
    /// A pixel's mass `‖w L‖` for radiance `rgb` and solid angle `w` — the same value
    /// `Moments::add_pixel` derives from the pixel's energy `w L`.
    #[inline]
    pub fn of_pixel(self, rgb: [f32; 3], w: f64) -> f64 {
        self.of([w * rgb[0] as f64, w * rgb[1] as f64, w * rgb[2] as f64])
    }
    /// ‖rgb‖ of an `f32` pixel.
    #[inline]
    pub fn of_f32(self, rgb: [f32; 3]) -> f64 {
        self.of([rgb[0] as f64, rgb[1] as f64, rgb[2] as f64])
    }
}
