//! Colour-managed input: the primaries and white point a file declares (OpenEXR's
//! `chromaticities` attribute, Radiance's `PRIMARIES=` line) and their conversion to the
//! working space every map is read into ([`ColorSpace`]: linear Rec. 709 with a D65 white
//! by default).
//!
//! The conversion of linear RGB in primaries `src` to primaries `dst` is
//! `M = XYZ←RGB(dst)⁻¹ · A · XYZ←RGB(src)`, where `XYZ←RGB(p)` is the normalised primary
//! matrix (SMPTE RP 177-1993: the primaries' XYZ columns at Y = 1, scaled so that RGB
//! (1, 1, 1) is the white point at Y = 1), and `A` is the Bradford chromatic adaptation from
//! `src`'s white to `dst`'s (the von Kries transform in Bradford's cone space, K. M. Lam 1985;
//! as in ICC.1 Annex E and the ACES documents; the identity when both whites are equal). So a
//! file's white (RGB 1, 1, 1 in its primaries) reads as white (1, 1, 1) in the working space.
//! A file that declares nothing is taken to be linear Rec. 709 / D65, as every renderer
//! writing `.hdr` and `.exr` assumes.

use serde::{Deserialize, Serialize};

/// CIE 1931 xy chromaticities of three primaries and a white point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Chromaticities {
    /// Red primary (x, y).
    pub red: [f64; 2],
    /// Green primary (x, y).
    pub green: [f64; 2],
    /// Blue primary (x, y).
    pub blue: [f64; 2],
    /// White point (x, y).
    pub white: [f64; 2],
}

/// ITU-R BT.709 primaries with the D65 white (sRGB's; IEC 61966-2-1).
pub const REC709: Chromaticities = Chromaticities { red: [0.64, 0.33], green: [0.30, 0.60], blue: [0.15, 0.06], white: [0.3127, 0.3290] };
/// ACES AP1 primaries (ACEScg, SMPTE S-2014-004) with the ACES white (≈ D60).
pub const ACES_AP1: Chromaticities = Chromaticities { red: [0.713, 0.293], green: [0.165, 0.830], blue: [0.128, 0.044], white: [0.32168, 0.33767] };
/// ACES AP0 primaries (ACES2065-1, SMPTE ST 2065-1) with the ACES white.
pub const ACES_AP0: Chromaticities = Chromaticities { red: [0.7347, 0.2653], green: [0.0, 1.0], blue: [0.0001, -0.0770], white: [0.32168, 0.33767] };

/// Bradford's cone response matrix (Lam 1985; ICC.1:2010 Annex E).
const BRADFORD: [[f64; 3]; 3] = [[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]];

/// Largest difference of a coordinate for two chromaticities to count as the same (the
/// `%g` and `half`/`float` roundings of writers).
const SAME_XY: f64 = 1e-4;

impl Chromaticities {
    /// True when every coordinate is within 1e-4 of `other`'s.
    pub fn approx_eq(&self, other: &Chromaticities) -> bool {
        self.coords().iter().zip(other.coords()).all(|(a, b)| (a - b).abs() <= SAME_XY)
    }

    fn coords(&self) -> [f64; 8] {
        [self.red[0], self.red[1], self.green[0], self.green[1], self.blue[0], self.blue[1], self.white[0], self.white[1]]
    }

    /// The well-known name of these chromaticities (`"Rec.709/D65"`, `"ACES AP1"`, …) or
    /// their coordinates.
    pub fn describe(&self) -> String {
        for (c, name) in [(REC709, "Rec.709 primaries, D65 white"), (ACES_AP1, "ACES AP1 primaries, ACES white"), (ACES_AP0, "ACES AP0 primaries, ACES white")] {
            if self.approx_eq(&c) {
                return name.to_string();
            }
        }
        let f = |p: [f64; 2]| format!("({}, {})", p[0], p[1]);
        format!("primaries R {} G {} B {}, white {}", f(self.red), f(self.green), f(self.blue), f(self.white))
    }

    /// Why these chromaticities cannot define an RGB space (a non-finite or zero `y`,
    /// collinear primaries, a white on a line through two of them), or `None`.
    pub fn problem(&self) -> Option<String> {
        if self.coords().iter().any(|v| !v.is_finite()) {
            return Some("a coordinate is not a finite number".into());
        }
        if [self.red, self.green, self.blue, self.white].iter().any(|p| p[1] == 0.0) || self.white[1] < 0.0 {
            return Some("a y coordinate is 0 (or the white's is negative)".into());
        }
        match rgb_to_xyz_scales(self) {
            None => Some("the primaries are collinear".into()),
            // A negative scale is allowed: AP0's blue has a negative Y (an imaginary primary).
            Some(s) if s.iter().any(|&v| !v.is_finite() || v.abs() < 1e-9) => Some("the white point lies on a line through two primaries".into()),
            Some(_) => None,
        }
    }
}

/// The working space a map's pixels are converted into on reading (`--color-space`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Linear Rec. 709 primaries, D65 white (linear sRGB): what renderers and engines
    /// take RGB light colours to be. The default.
    #[default]
    Rec709,
    /// ACEScg: AP1 primaries, ACES white.
    AcesCg,
    /// ACES2065-1: AP0 primaries, ACES white.
    Aces2065_1,
    /// No conversion: the pixels as stored, whatever the file declares.
    AsIs,
}

impl ColorSpace {
    /// Every working space, in `--help` order.
    pub const ALL: [ColorSpace; 4] = [ColorSpace::Rec709, ColorSpace::AcesCg, ColorSpace::Aces2065_1, ColorSpace::AsIs];

    /// The `--color-space` name: `rec709`, `acescg`, `aces2065-1` or `as-is`.
    pub fn name(self) -> &'static str {
        match self {
            ColorSpace::Rec709 => "rec709",
            ColorSpace::AcesCg => "acescg",
            ColorSpace::Aces2065_1 => "aces2065-1",
            ColorSpace::AsIs => "as-is",
        }
    }

    /// The space of a `--color-space` name; `None` for another word.
    pub fn parse(s: &str) -> Option<ColorSpace> {
        ColorSpace::ALL.into_iter().find(|c| c.name() == s)
    }

    /// Its primaries and white; `None` for [`ColorSpace::AsIs`].
    pub fn chromaticities(self) -> Option<Chromaticities> {
        match self {
            ColorSpace::Rec709 => Some(REC709),
            ColorSpace::AcesCg => Some(ACES_AP1),
            ColorSpace::Aces2065_1 => Some(ACES_AP0),
            ColorSpace::AsIs => None,
        }
    }
}

/// How a map's colours were read, recorded in [`crate::io::ImageMeta::color`] and a rule's
/// `source.color` (absent in the common case: nothing declared, Rec. 709 working space).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColorRecord {
    /// What the file declared; absent when it declared nothing usable.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub declared: Option<Chromaticities>,
    /// The working space (`--color-space` name) the pixels are in.
    pub working_space: String,
    /// What was done, in words.
    pub conversion: String,
    /// The matrix applied to every pixel's linear RGB (rows), absent when none was.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub matrix: Option<[[f64; 3]; 3]>,
}

impl ColorRecord {
    /// The primaries the pixels (and a rule's weights) are in: the working space's, or for
    /// `as-is` those the file declared (Rec. 709 when it declared none).
    pub fn pixel_chromaticities(&self) -> Chromaticities {
        ColorSpace::parse(&self.working_space).and_then(ColorSpace::chromaticities).or(self.declared).unwrap_or(REC709)
    }
}

/// What to do with a file's pixels: the record and the matrix to apply (`None` for none),
/// for pixels the file declares in `declared` (or nothing), read into `working`. `None`
/// record when nothing is to be recorded (nothing declared, Rec. 709 working space).
pub(crate) fn plan(declared: Option<Chromaticities>, working: ColorSpace) -> Option<ColorRecord> {
    if declared.is_none() && working == ColorSpace::Rec709 {
        return None;
    }
    let record = |conversion: String, matrix| Some(ColorRecord { declared, working_space: working.name().to_string(), conversion, matrix });
    let Some(dst) = working.chromaticities() else {
        return record("none (--color-space as-is): the pixels as stored".into(), None);
    };
    let src = declared.unwrap_or(REC709);
    let from = if declared.is_some() { src.describe() } else { format!("{} (nothing declared)", src.describe()) };
    if src.approx_eq(&dst) {
        return record(format!("none: the file's {from} are the working space's"), None);
    }
    let m = conversion_matrix(&src, &dst).expect("both chromaticities were checked");
    let adaptation = if (src.white[0] - dst.white[0]).abs() <= SAME_XY && (src.white[1] - dst.white[1]).abs() <= SAME_XY {
        "same white, no adaptation".to_string()
    } else {
        format!("Bradford adaptation from white ({}, {}) to ({}, {})", src.white[0], src.white[1], dst.white[0], dst.white[1])
    };
    record(format!("from {from} to {} ({adaptation})", dst.describe()), Some(m))
}

/// `M` with `rgb_dst = M · rgb_src` (see the module docs); `None` when either set of
/// chromaticities is degenerate.
pub fn conversion_matrix(src: &Chromaticities, dst: &Chromaticities) -> Option<[[f64; 3]; 3]> {
    let to_xyz = rgb_to_xyz(src)?;
    let from_xyz = invert(&rgb_to_xyz(dst)?)?;
    let adapt = bradford(white_xyz(src.white), white_xyz(dst.white))?;
    Some(mul(&from_xyz, &mul(&adapt, &to_xyz)))
}

/// The normalised primary matrix: RGB in `c`'s primaries → CIE XYZ, white at Y = 1.
pub fn rgb_to_xyz(c: &Chromaticities) -> Option<[[f64; 3]; 3]> {
    let s = rgb_to_xyz_scales(c)?;
    let p = primaries_xyz(c);
    Some(std::array::from_fn(|i| std::array::from_fn(|j| p[i][j] * s[j])))
}

/// The primaries' XYZ at Y = 1, as the columns of a matrix.
fn primaries_xyz(c: &Chromaticities) -> [[f64; 3]; 3] {
    let col = |p: [f64; 2]| white_xyz(p);
    let (r, g, b) = (col(c.red), col(c.green), col(c.blue));
    [[r[0], g[0], b[0]], [r[1], g[1], b[1]], [r[2], g[2], b[2]]]
}

/// The scales of the primaries' columns that make RGB (1, 1, 1) the white at Y = 1.
fn rgb_to_xyz_scales(c: &Chromaticities) -> Option<[f64; 3]> {
    let inv = invert(&primaries_xyz(c))?;
    let w = white_xyz(c.white);
    Some(apply(&inv, w))
}

/// XYZ at Y = 1 of chromaticity (x, y).
fn white_xyz([x, y]: [f64; 2]) -> [f64; 3] {
    [x / y, 1.0, (1.0 - x - y) / y]
}

/// Bradford adaptation of XYZ from white `src` to white `dst`.
fn bradford(src: [f64; 3], dst: [f64; 3]) -> Option<[[f64; 3]; 3]> {
    let (cs, cd) = (apply(&BRADFORD, src), apply(&BRADFORD, dst));
    let scale: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { cd[i] / cs[i] } else { 0.0 }));
    Some(mul(&invert(&BRADFORD)?, &mul(&scale, &BRADFORD)))
}

fn apply(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The inverse by cofactors; `None` for a (nearly) singular matrix.
fn invert(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    if !(det.abs() > 1e-12 * scale.powi(3)) {
        return None;
    }
    Some(std::array::from_fn(|i| std::array::from_fn(|j| c(j, i) / det)))
}

/// Applies `m` to every pixel (in `f64`).
pub(crate) fn convert_pixels(data: &mut [[f32; 3]], m: &[[f64; 3]; 3]) {
    use rayon::prelude::*;
    data.par_chunks_mut(1 << 14).for_each(|chunk| {
        for p in chunk {
            let v = apply(m, [p[0] as f64, p[1] as f64, p[2] as f64]);
            *p = [v[0] as f32, v[1] as f32, v[2] as f32];
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rec709_matrix_is_the_srgb_standard() {
        // IEC 61966-2-1's RGB → XYZ matrix (4 decimals).
        let m = rgb_to_xyz(&REC709).unwrap();
        let want = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i][j] - want[i][j]).abs() < 1e-4, "{m:?}");
            }
        }
    }

    #[test]
    fn degenerate_chromaticities_are_named() {
        let zero = Chromaticities { red: [0.0; 2], green: [0.0; 2], blue: [0.0; 2], white: [0.0; 2] };
        assert!(zero.problem().is_some());
        let collinear = Chromaticities { red: [0.1, 0.1], green: [0.2, 0.2], blue: [0.3, 0.3], white: [0.3127, 0.329] };
        assert!(collinear.problem().unwrap().contains("collinear"), "{:?}", collinear.problem());
        let on_side = Chromaticities { white: [0.47, 0.465], ..REC709 }; // midway from red to green
        assert!(on_side.problem().unwrap().contains("a line through two primaries"), "{:?}", on_side.problem());
        assert_eq!(ACES_AP0.problem(), None);
        assert_eq!(ColorSpace::parse("aces2065-1"), Some(ColorSpace::Aces2065_1));
        assert_eq!(plan(None, ColorSpace::Rec709), None);
        assert!(plan(Some(REC709), ColorSpace::Rec709).unwrap().matrix.is_none());
    }
}
