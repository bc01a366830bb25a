//! Plain in-memory images: linear RGB `f32` pixels, row-major, row 0 at the top.

use crate::error::{Error, Result};

/// Rec. 709 / sRGB-primaries relative luminance weights.
pub const REC709_LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Rec. 709 luminance of a linear RGB triple.
#[inline]
pub fn luminance(rgb: [f32; 3]) -> f64 {
    luminance_f64([rgb[0] as f64, rgb[1] as f64, rgb[2] as f64])
}

/// Rec. 709 luminance of a linear RGB triple of `f64` (a sum of pixels, a light's weight).
#[inline]
pub fn luminance_f64(rgb: [f64; 3]) -> f64 {
    REC709_LUMINANCE[0] * rgb[0] + REC709_LUMINANCE[1] * rgb[1] + REC709_LUMINANCE[2] * rgb[2]
}

/// A linear RGB image of `f32`, row-major, pixel `(x, y)` at `data[y * width + x]`, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` pixels.
    pub data: Vec<[f32; 3]>,
}

impl RgbImage {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        RgbImage { width, height, data: vec![[0.0; 3]; width * height] }
    }
    /// An image from pixels, for code that computed `data` for this size: **panics** unless
    /// `data.len()` is `width * height`. Pixels from outside envquad (an array, a binding)
    /// belong in [`RgbImage::try_from_data`].
    pub fn from_data(width: usize, height: usize, data: Vec<[f32; 3]>) -> Self {
        assert_eq!(data.len(), width * height, "RgbImage::from_data: {width}x{height} needs {} pixels", width * height);
        RgbImage { width, height, data }
    }
    /// An image from pixels, checked: an [`Error::InvalidInput`] about "image" unless
    /// `data.len()` is `width * height`. The values are not looked at (an image may hold
    /// anything; [`crate::envmap::EnvMap::try_new`] checks a map's).
    pub fn try_from_data(width: usize, height: usize, data: Vec<[f32; 3]>) -> Result<Self> {
        match width.checked_mul(height) {
            Some(n) if n == data.len() => Ok(RgbImage { width, height, data }),
            Some(n) => Err(Error::invalid_input("image", format!("a {width}x{height} image needs {n} pixels, got {}", data.len()))),
            None => Err(Error::invalid_input("image", format!("{width}x{height} pixels overflow the address space"))),
        }
    }
    /// Pixel `(x, y)`.
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.data[y * self.width + x]
    }
    /// Mutable pixel `(x, y)`.
    #[inline]
    pub fn get_mut(&mut self, x: usize, y: usize) -> &mut [f32; 3] {
        &mut self.data[y * self.width + x]
    }
    /// Bytes of pixel storage.
    pub fn size_bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<[f32; 3]>()
    }
}
