//! Reading and writing images: OpenEXR, Radiance .hdr, PFM, and tone-mapped PNG.
//!
//! - [`read_image`] reads an `.exr`, `.hdr` or `.pfm` file into a linear-RGB
//!   [`RgbImage`] (row 0 at the top) plus [`ImageMeta`] describing what was found. The
//!   format is chosen from the file's first bytes (its magic number), not its extension.
//!   [`read_image_bytes`] does the same for bytes already in memory.
//! - [`write_image`] writes by extension (`.exr`, `.hdr`, `.pfm`, `.png`); the individual
//!   writers are [`write_exr`], [`write_hdr`], [`write_pfm`] and [`write_png_tonemapped`].
//!   Every writer goes through [`write_atomically`]: a failed write never leaves a partial
//!   file behind, a symbolic link is followed (the file it names is replaced), and an
//!   existing target that is not a regular file (a FIFO, a device, a directory) is refused.
//!   [`OutputBatch`] writes several files all or nothing; [`check_output_path`] checks an
//!   output location before any work.
//!
//! Every reader's output passes through one post-processing step, so all formats obey
//! the same rules: negative channel values (DWAA/DWAB ringing, XYZ→RGB conversion) are
//! clamped to 0 and the affected pixels counted in [`ImageMeta::clamped_negative_pixels`];
//! NaN or infinite values are refused, or set to 0 and counted when
//! [`NonFinitePolicy::Zero`] is asked for.
//!
//! Headers are checked before any pixel memory is allocated: a zero width or height, more
//! than [`MAX_PIXELS`] pixels, or (for .hdr and .pfm) a claimed size the file is too short
//! to hold, is an [`Error::Format`] naming the file. Pixel memory (and a file's bytes) is
//! reserved fallibly: a map the allocator cannot hold is an [`Error::Io`] of kind
//! `OutOfMemory` saying how much its pixels need, not an aborted process.
//!
//! ```
//! use envquad::image::RgbImage;
//! use envquad::io::{read_image, write_image, FileFormat, ReadOptions};
//!
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("sky.exr");
//! let sky = RgbImage::from_data(2, 1, vec![[1.0, 2.0, 3.0], [0.5, 0.25, 0.0]]);
//! write_image(&path, &sky)?; // float RGB, ZIP: lossless
//! let loaded = read_image(&path, &ReadOptions::default())?;
//! assert_eq!(loaded.image, sky);
//! assert_eq!(loaded.meta.format, FileFormat::Exr);
//! assert_eq!(loaded.meta.compression.as_deref(), Some("ZIP"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod atomic;
mod color;
mod exr;
mod hdr;
mod pfm;
mod png;

pub use self::atomic::{check_output_path, remove_stale_temporaries, write_atomically, OutputBatch};
pub use self::color::{conversion_matrix, Chromaticities, ColorRecord, ColorSpace, ACES_AP0, ACES_AP1, REC709};
pub use self::exr::{write_exr, write_exr_envmap, EXR_PROJECTION_ATTRIBUTE};
pub use self::hdr::{write_hdr, RgbeConvention};
pub use self::pfm::write_pfm;
pub use self::png::{tonemap_to_srgb8, write_png_rgb8, write_png_tonemapped};

use std::path::Path;

use crate::error::{Error, Result};
use crate::image::RgbImage;

/// The largest image any reader accepts, in pixels (2^28 = 16384 × 16384): above this a
/// header is taken to be corrupt or hostile, and refused before allocating anything.
pub const MAX_PIXELS: u64 = 1 << 28;

/// What to do with NaN or infinite pixel values found in a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonFinitePolicy {
    /// Refuse the file with an [`Error::InvalidInput`] that counts the bad pixels.
    #[default]
    Error,
    /// Set every channel of such a pixel to 0 and count the pixel in
    /// [`ImageMeta::zeroed_nonfinite_pixels`].
    Zero,
}

/// Options for [`read_image`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// NaN/±Inf handling (default: refuse the file).
    pub nonfinite: NonFinitePolicy,
    /// How Radiance RGBE mantissas are decoded (default: Radiance's own `(m + 0.5)`).
    pub rgbe: RgbeConvention,
    /// The working space the pixels are converted to from the primaries the file declares
    /// (default: linear Rec. 709, D65; see [`ColorSpace`] and `io/color.rs`).
    pub color: ColorSpace,
}

/// The file formats [`read_image`] understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FileFormat {
    /// OpenEXR (`.exr`).
    Exr,
    /// Radiance RGBE/XYZE (`.hdr`, `.pic`).
    Hdr,
    /// Portable float map (`.pfm`).
    Pfm,
}

impl FileFormat {
    /// Lower-case short name, as recorded in rule files: `"exr"`, `"hdr"` or `"pfm"`.
    pub fn as_str(self) -> &'static str {
        match self {
            FileFormat::Exr => "exr",
            FileFormat::Hdr => "hdr",
            FileFormat::Pfm => "pfm",
        }
    }
}

impl std::fmt::Display for FileFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The projection an OpenEXR file declares in its `envmap` header attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExrEnvmap {
    /// `ENVMAP_LATLONG`: latitude-longitude (equirectangular).
    LatLong,
    /// `ENVMAP_CUBE`: six cube faces stacked vertically.
    Cube,
}

/// What a reader found in a file besides its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageMeta {
    /// The format, detected from the file's contents.
    pub format: FileFormat,
    /// The OpenEXR `envmap` attribute, if the file is an EXR that has one.
    pub exr_envmap: Option<ExrEnvmap>,
    /// envquad's own [`EXR_PROJECTION_ATTRIBUTE`] (`envquadProjection`), if the file is an
    /// EXR that has one: the projection name (`latlong`, `cube`, `hcross`, `vcross`,
    /// `angular`, `mirrorball`) envquad wrote it with, checked by `envmap::load`.
    pub exr_projection: Option<String>,
    /// The source channels the pixels came from, e.g. `"RGB"`, `"RGBA"` (alpha ignored),
    /// `"Y"` (gray, copied to R, G and B), `"XYZ"` (Radiance XYZE, converted to RGB), or with
    /// an EXR layer prefix such as `"diffuse.RGB"`.
    pub channels: String,
    /// For Radiance files: the RGBE decoding used, `"radiance (m+0.5)*2^(e-136)"` or
    /// `"truncate m*2^(e-136)"`.
    pub rgbe_decoding: Option<String>,
    /// How the pixels were stored: the OpenEXR compression name (`"NONE"`, `"ZIP"`, `"DWAA"`,
    /// ...) or, for Radiance files, `"RLE"`, `"flat"`, `"old-RLE"` or a `+`-joined mix.
    pub compression: Option<String>,
    /// Pixels with at least one negative channel; those channels were set to 0.
    pub clamped_negative_pixels: u64,
    /// Pixels with a NaN or infinite channel that were set to 0 (only with
    /// [`NonFinitePolicy::Zero`]).
    pub zeroed_nonfinite_pixels: u64,
    /// For Radiance files with `EXPOSURE=` lines: their product, which the pixel values
    /// have already been divided by.
    pub exposure: Option<f64>,
    /// What the reader ignored or repaired in the file's header, one sentence each (an
    /// `EXPOSURE=0` line, say); recorded in a rule's `source.notes` and printed by the CLI.
    pub warnings: Vec<String>,
    /// The primaries and white the file declares (OpenEXR `chromaticities`, Radiance
    /// `PRIMARIES=`), as found; `None` when it declares none (Photoshop's all-zero
    /// `PRIMARIES=` counts as none) or they were unusable (then a warning says why).
    pub declared_primaries: Option<Chromaticities>,
    /// How the colours were converted to [`ReadOptions::color`]; `None` when the file
    /// declares nothing and the working space is Rec. 709 (nothing to record).
    pub color: Option<ColorRecord>,
}

impl ImageMeta {
    /// Metadata for `format` with nothing else known yet.
    pub(crate) fn new(format: FileFormat, channels: impl Into<String>) -> Self {
        ImageMeta {
            format,
            exr_envmap: None,
            exr_projection: None,
            channels: channels.into(),
            rgbe_decoding: None,
            compression: None,
            clamped_negative_pixels: 0,
            zeroed_nonfinite_pixels: 0,
            exposure: None,
            warnings: Vec::new(),
            declared_primaries: None,
            color: None,
        }
    }
}

/// An image read from a file, with what was learnt about it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedImage {
    /// The pixels: linear RGB, finite and non-negative, row 0 at the top.
    pub image: RgbImage,
    /// Format, channels, compression and the post-processing counts.
    pub meta: ImageMeta,
}

/// Reads an OpenEXR, Radiance .hdr or PFM file.
///
/// The format is detected from the file's first bytes (OpenEXR magic `76 2f 31 01`,
/// Radiance `#?`, PFM `PF`/`Pf`), whatever its extension. Errors: [`Error::Io`] if the file
/// cannot be read; [`Error::Format`] for a truncated or malformed file, or one whose
/// extension names a format its contents do not have; [`Error::Unsupported`] for
/// other formats or unsupported features; [`Error::InvalidInput`] for NaN/Inf pixels under
/// [`NonFinitePolicy::Error`]. Every message names the file.
///
/// A PFM file's pixel rows are read from the file straight into the image (peak memory:
/// the image); other formats are read whole first, as [`read_image_bytes`] needs.
pub fn read_image(path: &Path, opts: &ReadOptions) -> Result<LoadedImage> {
    use std::io::Read;
    let io = |e| Error::io(path, e);
    let mut file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let mut bytes = Vec::new();
    (&mut file).take(HEAD_BYTES).read_to_end(&mut bytes).map_err(io)?;
    if (bytes.len() as u64) < len && detect_format(&bytes, path)? == FileFormat::Pfm {
        // A header that does not end within the first bytes is left to the whole-file
        // decoder, which gives the same errors for a bad one.
        if let Ok(header) = pfm::parse_header(&bytes, path) {
            drop(bytes);
            let (image, meta) = pfm::read_rows(file, len, &header, path)?;
            return finish(path, image, meta, opts);
        }
    }
    let rest = usize::try_from(len).unwrap_or(usize::MAX).saturating_sub(bytes.len());
    bytes.try_reserve_exact(rest).map_err(|_| {
        Error::io(path, std::io::Error::new(std::io::ErrorKind::OutOfMemory, format!("not enough memory to read the file's {len} bytes")))
    })?;
    file.read_to_end(&mut bytes).map_err(io)?;
    read_image_bytes(&bytes, path, opts)
}

/// How much of a file [`read_image`] reads to find its format and, for PFM, its header.
const HEAD_BYTES: u64 = 4096;

/// Like [`read_image`], for a file's contents already in memory; `name` is used in error
/// messages and to tell a wrong-magic file from an unknown format.
pub fn read_image_bytes(bytes: &[u8], name: &Path, opts: &ReadOptions) -> Result<LoadedImage> {
    let format = detect_format(bytes, name)?;
    let (image, meta) = match format {
        FileFormat::Exr => exr::decode(bytes, name)?,
        FileFormat::Hdr => hdr::decode(bytes, name, opts.rgbe)?,
        FileFormat::Pfm => pfm::decode(bytes, name)?,
    };
    finish(name, image, meta, opts)
}

/// Writes `image` in the format its extension names (case-insensitive): `.exr` (float RGB,
/// ZIP), `.hdr` (RLE RGBE), `.pfm` (little-endian), or `.png` (tone-mapped at exposure 0,
/// sRGB, 8 bit). Any other extension is an [`Error::Unsupported`]. The file appears only
/// once completely written (see [`write_atomically`]).
pub fn write_image(path: &Path, image: &RgbImage) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("exr") => write_exr(path, image),
        Some("hdr") | Some("pic") => write_hdr(path, image),
        Some("pfm") => write_pfm(path, image),
        Some("png") => write_png_tonemapped(path, image, 0.0),
        _ => Err(Error::unsupported(
            path,
            format!(
                "cannot choose an image format from the extension {}: use .exr, .hdr, .pfm or .png",
                ext.map_or_else(|| "(none)".to_string(), |e| format!(".{e}"))
            ),
        )),
    }
}

const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// The format of `bytes` by its magic number; `name`'s extension only sharpens the error.
fn detect_format(bytes: &[u8], name: &Path) -> Result<FileFormat> {
    if bytes.is_empty() {
        return Err(Error::format(name, "empty file (0 bytes)"));
    }
    if bytes.starts_with(&EXR_MAGIC) {
        return Ok(FileFormat::Exr);
    }
    if bytes.starts_with(b"#?") {
        return Ok(FileFormat::Hdr);
    }
    if bytes.len() >= 3 && (bytes.starts_with(b"PF") || bytes.starts_with(b"Pf")) && bytes[2].is_ascii_whitespace() {
        return Ok(FileFormat::Pfm);
    }
    let head: Vec<String> = bytes.iter().take(8).map(|b| format!("{b:02x}")).collect();
    let head = head.join(" ");
    let ext = name.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let expected = match ext.as_deref() {
        Some("exr") => Some("OpenEXR files start with 76 2f 31 01"),
        Some("hdr") | Some("pic") | Some("rgbe") => Some("Radiance files start with \"#?\" (e.g. \"#?RADIANCE\")"),
        Some("pfm") => Some("PFM files start with \"PF\" or \"Pf\" and a newline"),
        _ => None,
    };
    if let Some(expected) = expected {
        return Err(Error::format(name, format!("wrong magic number: the file starts with {head}, but {expected}")));
    }
    let what = if bytes.starts_with(b"\x89PNG") {
        "a PNG file (8-bit, not HDR)"
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        "a JPEG file (8-bit, not HDR)"
    } else {
        "not a known image format"
    };
    Err(Error::unsupported(
        name,
        format!("{what} (starts with {head}); envquad reads OpenEXR (.exr), Radiance (.hdr) and PFM (.pfm)"),
    ))
}

/// A `width × height` black image, its memory reserved fallibly: when the allocator cannot
/// give it (a 16384×16384 map needs 3 GiB), an [`Error::Io`] of kind `OutOfMemory` naming
/// `path` and how much memory the map needs, instead of the process aborting.
pub(crate) fn alloc_image(path: &Path, width: usize, height: usize) -> Result<RgbImage> {
    let mut data: Vec<[f32; 3]> = Vec::new();
    try_reserve(&mut data, width * height, path, width, height)?;
    data.resize(width * height, [0.0; 3]);
    Ok(RgbImage::from_data(width, height, data))
}

/// `v.try_reserve_exact(additional)` for reading a `width × height` map from `path`, with
/// [`alloc_image`]'s error.
pub(crate) fn try_reserve<T>(v: &mut Vec<T>, additional: usize, path: &Path, width: usize, height: usize) -> Result<()> {
    v.try_reserve_exact(additional).map_err(|_| out_of_memory(path, width, height, additional.saturating_mul(std::mem::size_of::<T>())))
}

/// Not enough memory to read a `width × height` map: `bytes` could not be reserved.
pub(crate) fn out_of_memory(path: &Path, width: usize, height: usize, bytes: usize) -> Error {
    let mib = |b: f64| b / (1024.0 * 1024.0);
    let pixels = (width as f64) * (height as f64);
    Error::io(
        path,
        std::io::Error::new(
            std::io::ErrorKind::OutOfMemory,
            format!(
                "not enough memory to read the {width}x{height} map: its pixels need {:.0} MiB as 32-bit floats, and {:.0} MiB more could not be reserved",
                mib(pixels * 12.0),
                mib(bytes as f64)
            ),
        ),
    )
}

/// Refuses zero-sized images and ones above [`MAX_PIXELS`]; every reader calls this on
/// the header's claimed size before allocating pixels.
pub(crate) fn check_dimensions(path: &Path, width: u64, height: u64) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::format(path, format!("zero-sized image ({width}x{height})")));
    }
    let pixels = width.saturating_mul(height);
    if pixels > MAX_PIXELS {
        return Err(Error::format(
            path,
            format!("image size {width}x{height} ({pixels} pixels) exceeds the limit of {MAX_PIXELS} (2^28) pixels"),
        ));
    }
    Ok(())
}

/// The post-processing every reader shares: refuse or zero NaN/Inf pixels per
/// `opts.nonfinite`; convert the colours to `opts.color` ([`color`]); clamp negatives to 0
/// and count them.
fn finish(path: &Path, mut image: RgbImage, mut meta: ImageMeta, opts: &ReadOptions) -> Result<LoadedImage> {
    let policy = opts.nonfinite;
    let nonfinite = image.data.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count() as u64;
    if nonfinite > 0 && policy == NonFinitePolicy::Error {
        return Err(Error::invalid_input(
            path.display().to_string(),
            format!(
                "{nonfinite} pixel{} NaN or infinite (pass --zero-nonfinite to set them to 0)",
                if nonfinite == 1 { " is" } else { "s are" }
            ),
        ));
    }
    if nonfinite > 0 {
        image.data.iter_mut().filter(|p| p.iter().any(|v| !v.is_finite())).for_each(|p| *p = [0.0; 3]);
    }
    if let Some(c) = meta.declared_primaries {
        if let Some(why) = c.problem() {
            meta.warnings.push(format!("the declared chromaticities ({}) are ignored: {why}; pixels taken as Rec.709", c.describe()));
            meta.declared_primaries = None;
        }
    }
    meta.color = color::plan(meta.declared_primaries, opts.color);
    if let Some(m) = meta.color.as_ref().and_then(|c| c.matrix) {
        color::convert_pixels(&mut image.data, &m);
        let overflowing = image.data.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count();
        if overflowing > 0 {
            return Err(Error::format(path, format!("{overflowing} pixel(s) leave the float range when converted to --color-space {}", opts.color.name())));
        }
    }
    let mut clamped = 0u64;
    for p in &mut image.data {
        if p.iter().any(|&v| v < 0.0) {
            clamped += 1;
            for v in p.iter_mut() {
                *v = v.max(0.0);
            }
        }
    }
    meta.clamped_negative_pixels += clamped;
    meta.zeroed_nonfinite_pixels += nonfinite;
    Ok(LoadedImage { image, meta })
}

/// Refuses to write an image with no pixels (no format here can hold one that reads back),
/// or one whose pixel vector is not `width × height` long (the fields are public).
pub(crate) fn check_writable(path: &Path, image: &RgbImage) -> Result<()> {
    match unencodable(image) {
        Some(what) => Err(Error::invalid_argument(format!("cannot write {what} to {}", path.display()))),
        None => Ok(()),
    }
}

/// What no encoder here can take, as the words for an error ("a zero-sized image (0x4)",
/// "a 8x4 image that holds 31 pixels"): an image with no pixels or whose pixel vector is not
/// `width × height` long; `None` for one that can be encoded.
pub(crate) fn unencodable(image: &RgbImage) -> Option<String> {
    let (w, h, n) = (image.width, image.height, image.data.len());
    if w == 0 || h == 0 {
        Some(format!("a zero-sized image ({w}x{h})"))
    } else if w.checked_mul(h) != Some(n) {
        Some(format!("a {w}x{h} image that holds {n} pixels"))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name() -> &'static Path {
        Path::new("some/dir/map.hdr")
    }

    #[test]
    fn finish_clamps_negatives_and_counts_pixels_not_channels() {
        let img = RgbImage::from_data(3, 1, vec![[-1.0, -2.0, 3.0], [0.5, 0.5, 0.5], [1.0, -0.0, -1e-9]]);
        let out = finish(name(), img, ImageMeta::new(FileFormat::Hdr, "RGB"), &ReadOptions::default()).unwrap();
        assert_eq!(out.meta.clamped_negative_pixels, 2);
        assert_eq!(out.image.data, vec![[0.0, 0.0, 3.0], [0.5, 0.5, 0.5], [1.0, 0.0, 0.0]]);
    }

    #[test]
    fn finish_refuses_nonfinite_with_count_and_file_name() {
        let img = RgbImage::from_data(4, 1, vec![[f32::NAN, 0.0, 0.0], [0.0, f32::INFINITY, 0.0], [1.0; 3], [0.0, 0.0, f32::NEG_INFINITY]]);
        let err = finish(name(), img, ImageMeta::new(FileFormat::Hdr, "RGB"), &ReadOptions::default()).unwrap_err();
        assert!(matches!(err, Error::InvalidInput { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains("map.hdr") && msg.contains("3 pixels are NaN or infinite"), "{msg}");
        assert!(msg.contains("--zero-nonfinite"), "{msg}");
    }

    #[test]
    fn finish_zero_policy_zeroes_and_counts_nonfinite_separately_from_negatives() {
        let img = RgbImage::from_data(3, 1, vec![[f32::NAN, -1.0, 2.0], [-1.0, 1.0, 1.0], [2.0; 3]]);
        let out = finish(name(), img, ImageMeta::new(FileFormat::Pfm, "RGB"), &ReadOptions { nonfinite: NonFinitePolicy::Zero, ..Default::default() }).unwrap();
        assert_eq!(out.meta.zeroed_nonfinite_pixels, 1);
        assert_eq!(out.meta.clamped_negative_pixels, 1);
        assert_eq!(out.image.data, vec![[0.0; 3], [0.0, 1.0, 1.0], [2.0; 3]]);
    }

    #[test]
    fn dimensions_zero_and_limit() {
        let e = check_dimensions(name(), 0, 512).unwrap_err();
        assert!(e.to_string().contains("zero-sized image"), "{e}");
        assert!(check_dimensions(name(), 1 << 14, 1 << 14).is_ok());
        let e = check_dimensions(name(), (1 << 14) + 1, 1 << 14).unwrap_err();
        assert!(e.to_string().contains("exceeds the limit"), "{e}");
        assert!(check_dimensions(name(), u64::MAX, u64::MAX).is_err());
    }

    #[test]
    fn detect_by_magic_not_extension() {
        let p = Path::new("x.png");
        assert_eq!(detect_format(&[0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0], p).unwrap(), FileFormat::Exr);
        assert_eq!(detect_format(b"#?RGBE\n", p).unwrap(), FileFormat::Hdr);
        assert_eq!(detect_format(b"Pf\n1 1\n-1\n", p).unwrap(), FileFormat::Pfm);
        assert!(matches!(detect_format(b"P6\n1 1\n255\n", p), Err(Error::Unsupported { .. })));
        assert!(matches!(detect_format(b"P6\n1 1\n255\n", Path::new("a.pfm")), Err(Error::Format { .. })));
        assert!(matches!(detect_format(b"", p), Err(Error::Format { .. })));
    }

    #[test]
    fn write_image_refuses_unknown_extension() {
        let e = write_image(Path::new("/nonexistent/out.tiff"), &RgbImage::new(1, 1)).unwrap_err();
        assert!(matches!(e, Error::Unsupported { .. }), "{e:?}");
        assert!(e.to_string().contains("out.tiff") && e.to_string().contains(".tiff"), "{e}");
    }
}
