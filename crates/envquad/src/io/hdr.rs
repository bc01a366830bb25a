//! Radiance RGBE/XYZE (`.hdr`, `.pic`) reading and writing, implemented from the format's
//! definition in Radiance's `color.c` (`colr_color`, `setcolr`, `freadcolrs`,
//! `fwritecolrs`) and `resolu.c` (`str2resolu`).
//!
//! A file is a text header (`#?RADIANCE` or `#?RGBE` first, then `NAME=value` lines, ended
//! by a blank line), a resolution line such as `-Y 512 +X 1024`, and scanlines of 4-byte
//! pixels (three mantissas sharing one exponent byte), each stored flat, with the
//! 1991-era run-length repeats (`1 1 1 n`), or with the newer per-component RLE that
//! starts with the bytes `2 2 hi lo`.
//!
//! Header lines read: `FORMAT=32-bit_rle_rgbe` and `FORMAT=32-bit_rle_xyze` (no `FORMAT`
//! line means RGBE, as in Radiance); `EXPOSURE=` (several multiply; pixel values are
//! divided by the product, which Radiance defines as the factor already applied to them).
//! An `EXPOSURE=` that is not a positive number (FreeImage writes `EXPOSURE=0` for none) is
//! ignored, with one warning in [`ImageMeta::warnings`]. The header variants of Photoshop,
//! HDRShop, PTGui, Blender, ImageMagick, OpenImageIO, FreeImage and Radiance's own tools
//! are read (see `parse_header`; `tests/io_hdr.rs` holds one header of each).
//! `PRIMARIES=` (eight numbers: red, green, blue and white xy) is reported in
//! [`ImageMeta::declared_primaries`] and applied by the shared post-processing
//! (`io/color.rs`); all zeros (Photoshop's) means none. Ignored, by design: `COLORCORR=` (a per-channel correction that display
//! programs apply; the pixel values are returned as stored), `PIXASPECT=`, `VIEW=`,
//! `SOFTWARE=` and comments.

use std::path::Path;

use crate::error::{Error, Result};
use crate::image::RgbImage;

use super::{check_dimensions, check_writable, write_atomically, FileFormat, ImageMeta};

/// How an RGBE pixel's mantissa byte `m` with exponent byte `e` is decoded (`e == 0` is
/// black in both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RgbeConvention {
    /// `(m + 0.5) · 2^(e − 136)`: Radiance's own `colr_color`. Since Radiance's writer
    /// truncates, this decodes each value to the centre of its quantization interval,
    /// which makes the decoded values unbiased. The format's own definition; the default.
    #[default]
    Radiance,
    /// `m · 2^(e − 136)`: what stb_image (and so pbrt-v4 and many engines) do; it reads
    /// about 0.2–1 % darker than [`RgbeConvention::Radiance`] on typical maps.
    Truncate,
}

impl RgbeConvention {
    /// The description recorded in [`ImageMeta::rgbe_decoding`].
    pub fn describe(self) -> &'static str {
        match self {
            RgbeConvention::Radiance => "radiance (m+0.5)*2^(e-136)",
            RgbeConvention::Truncate => "truncate m*2^(e-136)",
        }
    }
}

/// CIE XYZ → linear Rec. 709 RGB (D65), the standard sRGB matrix (IEC 61966-2-1).
/// Radiance itself converts with its own primaries and an equal-energy white; the two
/// differ by under 2 % for neutral colours.
const XYZ_TO_REC709: [[f64; 3]; 3] = [
    [3.2404542, -1.5371385, -0.4985314],
    [-0.9692660, 1.8760108, 0.0415560],
    [0.0556434, -0.2040259, 1.0572252],
];

/// Radiance's bounds for the new RLE: shorter or longer scanlines are stored flat.
const MIN_RLE_SCANLINE: usize = 8;
const MAX_RLE_SCANLINE: usize = 0x7fff;

/// The pixel colour encoding a `FORMAT=` line declares.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum ColorFormat {
    #[default]
    Rgbe,
    Xyze,
}

/// How a resolution line lays scanlines over the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Orientation {
    /// Scanlines run along X (rows); otherwise along Y (columns).
    y_major: bool,
    /// `-X`: within or across scanlines, X decreases (right to left).
    x_decreasing: bool,
    /// `-Y`: Y decreases, i.e. top to bottom (Radiance's Y axis points up).
    y_decreasing: bool,
}

/// What the header and resolution line said.
#[derive(Debug)]
struct Header {
    color: ColorFormat,
    exposure: Option<f64>,
    width: usize,
    height: usize,
    orientation: Orientation,
    /// Offset of the first pixel byte.
    data_start: usize,
    /// What was ignored, for [`ImageMeta::warnings`].
    warnings: Vec<String>,
    /// The `PRIMARIES=` line's chromaticities (an RGBE file's only).
    primaries: Option<super::Chromaticities>,
}

/// Why a scanline could not be decoded.
enum ScanlineError {
    Truncated,
    Corrupt(String),
}

/// How one scanline was stored.
#[derive(Clone, Copy, PartialEq, Eq)]
enum ScanlineKind {
    Flat,
    OldRle,
    NewRle,
}

/// Decodes a Radiance file's bytes into linear RGB (before the shared post-processing).
pub(crate) fn decode(bytes: &[u8], path: &Path, convention: RgbeConvention) -> Result<(RgbImage, ImageMeta)> {
    let header = parse_header(bytes, path)?;
    let (width, height) = (header.width, header.height);
    let o = header.orientation;
    let (scanline_count, scanline_len) = if o.y_major { (height, width) } else { (width, height) };
    let data = &bytes[header.data_start..];
    // Every scanline takes at least 4 bytes whatever its encoding; refuse a claim the file
    // cannot hold before allocating anything.
    if (data.len() as u64) < 4 * scanline_count as u64 {
        return Err(Error::format(
            path,
            format!(
                "truncated: the header claims {width}x{height} pixels ({scanline_count} scanlines) but only {} bytes of pixel data follow (at least 4 per scanline needed)",
                data.len()
            ),
        ));
    }

    // Decode all RGBE scanlines first, growing the buffer as data is actually found, so a
    // truncated file costs memory only for what it holds (up front, at most one pixel is
    // reserved per byte of pixel data); the float image is allocated once all are read.
    let total = width * height;
    let mut rgbe: Vec<[u8; 4]> = Vec::new();
    super::try_reserve(&mut rgbe, total.min(data.len()), path, width, height)?;
    let mut scan = vec![[0u8; 4]; scanline_len];
    let mut pos = 0usize;
    let mut kinds = [false; 3];
    for k in 0..scanline_count {
        match read_scanline(data, &mut pos, &mut scan) {
            Ok(kind) => kinds[kind as usize] = true,
            Err(ScanlineError::Truncated) => {
                return Err(Error::format(
                    path,
                    format!("truncated: pixel data ends in scanline {} of {scanline_count} ({k} complete)", k + 1),
                ))
            }
            Err(ScanlineError::Corrupt(why)) => {
                return Err(Error::format(path, format!("corrupt pixel data in scanline {} of {scanline_count}: {why}", k + 1)))
            }
        }
        if rgbe.capacity() - rgbe.len() < scan.len() {
            // Grow by doubling, fallibly (`extend` would abort on a failed allocation).
            let want = (rgbe.capacity().max(scan.len()) * 2).min(total) - rgbe.len();
            super::try_reserve(&mut rgbe, want.max(scan.len()), path, width, height)?;
        }
        rgbe.extend_from_slice(&scan);
    }

    let exposure = header.exposure.unwrap_or(1.0);
    let lut = mantissa_table(convention);
    let mut image = super::alloc_image(path, width, height)?;
    for k in 0..scanline_count {
        for j in 0..scanline_len {
            let (x, y) = if o.y_major {
                (if o.x_decreasing { width - 1 - j } else { j }, if o.y_decreasing { k } else { height - 1 - k })
            } else {
                (if o.x_decreasing { width - 1 - k } else { k }, if o.y_decreasing { j } else { height - 1 - j })
            };
            let c = decode_pixel(rgbe[k * scanline_len + j], &lut);
            let c = match header.color {
                ColorFormat::Rgbe => c,
                ColorFormat::Xyze => xyz_to_rgb(c),
            };
            *image.get_mut(x, y) = [(c[0] / exposure) as f32, (c[1] / exposure) as f32, (c[2] / exposure) as f32];
        }
    }
    // A finite RGBE value divided by the header's EXPOSURE can leave the f32 range; the
    // header is then the problem, not the pixels (which `--zero-nonfinite` would zero).
    if exposure != 1.0 {
        let overflowing = image.data.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count();
        if overflowing > 0 {
            return Err(Error::format(
                path,
                format!("EXPOSURE={exposure:e} in the header scales {overflowing} pixel(s) beyond the float range (pixel values are divided by it); the header's EXPOSURE is wrong"),
            ));
        }
    }

    let mut meta = ImageMeta::new(
        FileFormat::Hdr,
        match header.color {
            ColorFormat::Rgbe => "RGB",
            ColorFormat::Xyze => "XYZ",
        },
    );
    meta.rgbe_decoding = Some(convention.describe().to_string());
    let names = ["flat", "old-RLE", "RLE"];
    let used: Vec<&str> = (0..3).filter(|&i| kinds[i]).map(|i| names[i]).collect();
    meta.compression = Some(used.join("+"));
    meta.exposure = header.exposure;
    meta.warnings = header.warnings;
    if header.color == ColorFormat::Rgbe {
        meta.declared_primaries = header.primaries;
    }
    Ok((image, meta))
}

/// `(m + 0.5)` or `m` for each mantissa byte.
fn mantissa_table(convention: RgbeConvention) -> [f64; 256] {
    let offset = match convention {
        RgbeConvention::Radiance => 0.5,
        RgbeConvention::Truncate => 0.0,
    };
    std::array::from_fn(|m| m as f64 + offset)
}

/// One RGBE (or XYZE) pixel to three linear values, exactly (in `f64`).
#[inline]
fn decode_pixel(p: [u8; 4], mantissa: &[f64; 256]) -> [f64; 3] {
    if p[3] == 0 {
        return [0.0; 3];
    }
    let scale = pow2(p[3] as i32 - 136);
    [mantissa[p[0] as usize] * scale, mantissa[p[1] as usize] * scale, mantissa[p[2] as usize] * scale]
}

/// `2^e` for `-1022 <= e <= 1023`, exactly.
#[inline]
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

fn xyz_to_rgb(xyz: [f64; 3]) -> [f64; 3] {
    let m = &XYZ_TO_REC709;
    std::array::from_fn(|i| m[i][0] * xyz[0] + m[i][1] * xyz[1] + m[i][2] * xyz[2])
}

/// Parses the header and resolution line.
///
/// Lenient where writers differ, as Radiance's own `getheader` is: any `#?` identifier
/// (`#?RADIANCE`, `#?RGBE`), `#` comments, lines without `=` (Radiance tools record their
/// command lines there), `KEY = value` with spaces, keys in any case, CRLF line ends, and
/// extra blank lines before the resolution line. Unknown keys are ignored.
fn parse_header(bytes: &[u8], path: &Path) -> Result<Header> {
    let mut pos = 0usize;
    let mut next_line = |what: &str| -> Result<&[u8]> {
        let rest = &bytes[pos..];
        let end = rest.iter().position(|&b| b == b'\n').ok_or_else(|| {
            Error::format(path, format!("truncated: the file ends inside the {what} (no end of line)"))
        })?;
        pos += end + 1;
        let line = &rest[..end];
        Ok(line.strip_suffix(b"\r").unwrap_or(line))
    };
    let first = next_line("header")?;
    if !first.starts_with(b"#?") {
        return Err(Error::format(path, "not a Radiance file: the first line does not start with \"#?\""));
    }
    let mut fields = HeaderFields::default();
    let mut in_header = true;
    let res = loop {
        let line = next_line(if in_header { "header" } else { "resolution line" })?;
        let text = String::from_utf8_lossy(line);
        let text = text.trim();
        if text.is_empty() {
            in_header = false;
            continue;
        }
        if in_header || (text.starts_with('#') || text.contains('=')) && parse_resolution(text).is_none() {
            // Still the header (or a header line after a stray blank line: a resolution line
            // never starts with '#' or holds '=').
            fields.read_line(text, path)?;
            continue;
        }
        break text.to_string();
    };
    let (width, height, orientation) =
        parse_resolution(&res).ok_or_else(|| Error::format(path, format!("bad resolution line {res:?} (expected e.g. \"-Y 512 +X 1024\")")))?;
    check_dimensions(path, width, height)?;
    let mut warnings = Vec::new();
    if !fields.ignored_exposures.is_empty() {
        warnings.push(format!(
            "{} ignored: EXPOSURE must be a positive number (some writers, e.g. FreeImage, put 0 for none); pixel values taken as stored",
            fields.ignored_exposures.join(", ")
        ));
    }
    warnings.extend(fields.bad_primaries.map(|line| format!("{line} ignored: PRIMARIES must be 8 numbers (red, green, blue and white x y)")));
    Ok(Header { color: fields.color, exposure: fields.exposure, width: width as usize, height: height as usize, orientation, data_start: pos, warnings, primaries: fields.primaries })
}

/// The header lines' values, as they are read.
#[derive(Default)]
struct HeaderFields {
    color: ColorFormat,
    /// Product of the usable `EXPOSURE=` values.
    exposure: Option<f64>,
    /// `EXPOSURE=` lines that are not a positive number, as written.
    ignored_exposures: Vec<String>,
    /// The last usable `PRIMARIES=` line; all zeros (Photoshop's) is none.
    primaries: Option<super::Chromaticities>,
    /// The last `PRIMARIES=` line that is not 8 numbers, as written.
    bad_primaries: Option<String>,
}

impl HeaderFields {
    /// Reads one non-blank header line (trimmed).
    fn read_line(&mut self, text: &str, path: &Path) -> Result<()> {
        if text.starts_with('#') {
            return Ok(());
        }
        let Some((key, value)) = text.split_once('=') else {
            return Ok(()); // a program's command line
        };
        let (key, value) = (key.trim(), value.trim());
        if key.eq_ignore_ascii_case("FORMAT") {
            self.color = match value {
                v if v.eq_ignore_ascii_case("32-bit_rle_rgbe") => ColorFormat::Rgbe,
                v if v.eq_ignore_ascii_case("32-bit_rle_xyze") => ColorFormat::Xyze,
                other => {
                    return Err(Error::unsupported(
                        path,
                        format!("FORMAT={other} (only 32-bit_rle_rgbe and 32-bit_rle_xyze are Radiance pixel formats)"),
                    ))
                }
            };
        } else if key.eq_ignore_ascii_case("EXPOSURE") {
            // Radiance reads the value with atof: the first number on the line.
            let e = value.split_whitespace().next().and_then(|t| t.parse::<f64>().ok());
            match e {
                Some(e) if e.is_finite() && e > 0.0 => self.exposure = Some(self.exposure.unwrap_or(1.0) * e),
                _ => self.ignored_exposures.push(format!("EXPOSURE={value}")),
            }
        } else if key.eq_ignore_ascii_case("PRIMARIES") {
            let v: Vec<f64> = value.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            if v.len() != 8 || value.split_whitespace().count() != 8 {
                self.bad_primaries = Some(format!("PRIMARIES={value}"));
                self.primaries = None;
            } else if v.iter().all(|&x| x == 0.0) {
                self.primaries = None;
            } else {
                self.primaries = Some(super::Chromaticities { red: [v[0], v[1]], green: [v[2], v[3]], blue: [v[4], v[5]], white: [v[6], v[7]] });
                self.bad_primaries = None;
            }
        }
        Ok(())
    }
}

/// `"-Y 512 +X 1024"` → (width 1024, height 512, orientation); `None` if malformed.
fn parse_resolution(line: &str) -> Option<(u64, u64, Orientation)> {
    let t: Vec<&str> = line.split_whitespace().collect();
    if t.len() != 4 {
        return None;
    }
    let axis = |s: &str| -> Option<(bool, char)> {
        let mut c = s.chars();
        let sign = c.next()?;
        let ax = c.next()?;
        if c.next().is_some() || !matches!(sign, '+' | '-') || !matches!(ax, 'X' | 'Y') {
            return None;
        }
        Some((sign == '-', ax))
    };
    let (dec1, ax1) = axis(t[0])?;
    let (dec2, ax2) = axis(t[2])?;
    if ax1 == ax2 {
        return None;
    }
    let n1: u64 = t[1].parse().ok()?;
    let n2: u64 = t[3].parse().ok()?;
    Some(if ax1 == 'Y' {
        (n2, n1, Orientation { y_major: true, x_decreasing: dec2, y_decreasing: dec1 })
    } else {
        (n1, n2, Orientation { y_major: false, x_decreasing: dec1, y_decreasing: dec2 })
    })
}

/// Reads one scanline of `out.len()` pixels at `*pos`, as Radiance's `freadcolrs` does.
fn read_scanline(data: &[u8], pos: &mut usize, out: &mut [[u8; 4]]) -> std::result::Result<ScanlineKind, ScanlineError> {
    let len = out.len();
    let first: [u8; 4] = data.get(*pos..*pos + 4).ok_or(ScanlineError::Truncated)?.try_into().unwrap();
    let new_rle = (MIN_RLE_SCANLINE..=MAX_RLE_SCANLINE).contains(&len) && first[0] == 2 && first[1] == 2 && first[2] & 0x80 == 0;
    if !new_rle {
        return read_flat_or_old_rle(data, pos, out);
    }
    let encoded_len = (first[2] as usize) << 8 | first[3] as usize;
    if encoded_len != len {
        return Err(ScanlineError::Corrupt(format!("RLE scanline length {encoded_len}, expected {len}")));
    }
    *pos += 4;
    for c in 0..4 {
        let mut j = 0usize;
        while j < len {
            let code = *data.get(*pos).ok_or(ScanlineError::Truncated)? as usize;
            *pos += 1;
            if code > 128 {
                let n = code & 127;
                let v = *data.get(*pos).ok_or(ScanlineError::Truncated)?;
                *pos += 1;
                if j + n > len {
                    return Err(ScanlineError::Corrupt(format!("run of {n} overruns the scanline at pixel {j} of {len}")));
                }
                out[j..j + n].iter_mut().for_each(|p| p[c] = v);
                j += n;
            } else {
                if j + code > len {
                    return Err(ScanlineError::Corrupt(format!("{code} literal bytes overrun the scanline at pixel {j} of {len}")));
                }
                let src = data.get(*pos..*pos + code).ok_or(ScanlineError::Truncated)?;
                for (p, &v) in out[j..j + code].iter_mut().zip(src) {
                    p[c] = v;
                }
                *pos += code;
                j += code;
            }
        }
    }
    Ok(ScanlineKind::NewRle)
}

/// Flat pixels, with the old-style repeat markers `1 1 1 n` (consecutive markers form
/// one count, 8 bits more significant each).
fn read_flat_or_old_rle(data: &[u8], pos: &mut usize, out: &mut [[u8; 4]]) -> std::result::Result<ScanlineKind, ScanlineError> {
    let len = out.len();
    let mut kind = ScanlineKind::Flat;
    let mut i = 0usize;
    let mut shift = 0u32;
    while i < len {
        let p: [u8; 4] = data.get(*pos..*pos + 4).ok_or(ScanlineError::Truncated)?.try_into().unwrap();
        *pos += 4;
        if p[0] == 1 && p[1] == 1 && p[2] == 1 {
            if i == 0 {
                return Err(ScanlineError::Corrupt("a run-length repeat at the start of a scanline".into()));
            }
            let count = (p[3] as u64) << shift.min(40);
            if count > (len - i) as u64 {
                return Err(ScanlineError::Corrupt(format!("a repeat of {count} overruns the scanline at pixel {i} of {len}")));
            }
            let prev = out[i - 1];
            out[i..i + count as usize].iter_mut().for_each(|q| *q = prev);
            i += count as usize;
            shift += 8;
            kind = ScanlineKind::OldRle;
        } else {
            out[i] = p;
            i += 1;
            shift = 0;
        }
    }
    Ok(kind)
}

/// Radiance's `setcolr`: the largest component's `frexp` mantissa scaled to 256 and
/// truncated; negatives become 0, values below 1e-32 black, values past the largest
/// representable exponent saturate.
pub(crate) fn float_to_rgbe(rgb: [f32; 3]) -> [u8; 4] {
    let [r, g, b] = rgb.map(|v| (v as f64).max(0.0));
    let d = r.max(g).max(b);
    if d <= 1e-32 {
        return [0; 4];
    }
    let (mut mant, mut e) = frexp(d);
    if e > 127 {
        // Above 2^127: saturate at the largest encodable value (mantissa 255, e = 127).
        e = 127;
        mant = d / pow2(127);
    }
    let scale = mant * 256.0 / d;
    // `as u8` truncates (and saturates at 255), as C's conversion does for in-range values.
    [(r * scale) as u8, (g * scale) as u8, (b * scale) as u8, (e + 128) as u8]
}

/// `frexp` for positive normal `d`: `d = m · 2^e` with `0.5 <= m < 1`.
fn frexp(d: f64) -> (f64, i32) {
    let bits = d.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    let e = exp_bits - 1022;
    let m = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1022u64 << 52));
    (m, e)
}

/// Writes `image` as a Radiance RGBE file: standard orientation `-Y H +X W`, new-style RLE
/// scanlines (flat for widths outside 8..=32767, as Radiance does), Radiance's truncating
/// float→RGBE conversion. Negative values are written as 0; NaN or infinite values are an
/// [`Error::InvalidInput`] (RGBE cannot hold them). Written atomically.
pub fn write_hdr(path: &Path, image: &RgbImage) -> Result<()> {
    check_writable(path, image)?;
    let bad = image.data.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count();
    if bad > 0 {
        return Err(Error::invalid_input(
            path.display().to_string(),
            format!("cannot write {bad} NaN or infinite pixels to a Radiance file"),
        ));
    }
    let bytes = encode(image);
    write_atomically(path, |w| w.write_all(&bytes))
}

/// The complete file for `image`.
fn encode(image: &RgbImage) -> Vec<u8> {
    let (w, h) = (image.width, image.height);
    let mut out = Vec::with_capacity(64 + w * h * 4);
    out.extend_from_slice(b"#?RADIANCE\n# Written by envquad\nFORMAT=32-bit_rle_rgbe\n\n");
    out.extend_from_slice(format!("-Y {h} +X {w}\n").as_bytes());
    let mut scan: Vec<[u8; 4]> = Vec::with_capacity(w);
    let mut component = vec![0u8; w];
    for row in image.data.chunks_exact(w) {
        scan.clear();
        scan.extend(row.iter().map(|&p| float_to_rgbe(p)));
        if !(MIN_RLE_SCANLINE..=MAX_RLE_SCANLINE).contains(&w) {
            scan.iter().for_each(|p| out.extend_from_slice(p));
            continue;
        }
        out.extend_from_slice(&[2, 2, (w >> 8) as u8, (w & 0xff) as u8]);
        for c in 0..4 {
            for (v, p) in component.iter_mut().zip(&scan) {
                *v = p[c];
            }
            rle_component(&component, &mut out);
        }
    }
    out
}

/// Radiance's per-component RLE: runs of 4 to 127 equal bytes as `128 + n, value`,
/// everything else as literals of up to 128 bytes (`n, bytes...`).
fn rle_component(v: &[u8], out: &mut Vec<u8>) {
    const MIN_RUN: usize = 4;
    let n = v.len();
    let run_at = |i: usize, max: usize| {
        let mut r = 1;
        while i + r < n && r < max && v[i + r] == v[i] {
            r += 1;
        }
        r
    };
    let mut i = 0;
    while i < n {
        let run = run_at(i, 127);
        if run >= MIN_RUN {
            out.push((128 + run) as u8);
            out.push(v[i]);
            i += run;
            continue;
        }
        let start = i;
        while i < n && i - start < 128 && run_at(i, MIN_RUN) < MIN_RUN {
            i += 1;
        }
        out.push((i - start) as u8);
        out.extend_from_slice(&v[start..i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("t/test.hdr")
    }

    #[test]
    fn rgbe_encode_matches_radiance_examples() {
        // 1.0 = 0.5 · 2^1 → mantissa 128, exponent 129.
        assert_eq!(float_to_rgbe([1.0, 0.5, 0.0]), [128, 64, 0, 129]);
        // 255.99 / 256 of the scale stays 255 (truncation, no overflow to 256).
        assert_eq!(float_to_rgbe([0.999_999, 0.0, 0.0]), [255, 0, 0, 128]);
        assert_eq!(float_to_rgbe([-1.0, 2.0, 0.0]), [0, 128, 0, 130]);
        assert_eq!(float_to_rgbe([1e-33, 0.0, 0.0]), [0; 4]);
        assert_eq!(float_to_rgbe([f32::MAX, 0.0, 0.0])[3], 255);
    }

    #[test]
    fn rgbe_decode_conventions() {
        let rad = mantissa_table(RgbeConvention::Radiance);
        let tru = mantissa_table(RgbeConvention::Truncate);
        assert_eq!(decode_pixel([128, 64, 0, 129], &rad), [128.5 / 128.0, 64.5 / 128.0, 0.5 / 128.0]);
        assert_eq!(decode_pixel([128, 64, 0, 129], &tru), [1.0, 0.5, 0.0]);
        assert_eq!(decode_pixel([200, 10, 3, 0], &rad), [0.0; 3]);
    }

    #[test]
    fn encode_decode_relative_error_bound() {
        // Truncating encoder + mid-interval decoder: error ≤ half a step of the largest
        // component's mantissa, i.e. ≤ 1/256 of that component relative.
        let tab = mantissa_table(RgbeConvention::Radiance);
        let mut worst = 0.0f64;
        for i in 0..20000 {
            let v = (1.0001f64).powi(i * 7) * 1e-3;
            let d = decode_pixel(float_to_rgbe([v as f32, 0.0, 0.0]), &tab)[0];
            worst = worst.max(((d - v as f32 as f64) / v).abs());
        }
        assert!(worst <= 1.0 / 256.0 + 1e-9, "worst {worst}");
        assert!(worst > 1.0 / 1024.0, "suspiciously exact: {worst}");
    }

    #[test]
    fn rle_roundtrip_on_runs_and_literals() {
        let mut v = vec![];
        v.extend([7u8; 300]);
        v.extend(0..=255u8);
        v.extend([1, 1, 1, 2, 2, 3, 3, 3, 3, 9]);
        let mut enc = vec![2, 2, (v.len() >> 8) as u8, (v.len() & 255) as u8];
        for _ in 0..4 {
            rle_component(&v, &mut enc);
        }
        let mut out = vec![[0u8; 4]; v.len()];
        let mut pos = 0;
        assert!(matches!(read_scanline(&enc, &mut pos, &mut out), Ok(ScanlineKind::NewRle)));
        assert_eq!(pos, enc.len());
        assert!(out.iter().zip(&v).all(|(o, &x)| o == &[x; 4]));
        // Worst case overhead: one count byte per 128 literals.
        let mut lit = vec![];
        rle_component(&(0..=255u8).cycle().take(1024).collect::<Vec<_>>(), &mut lit);
        assert_eq!(lit.len(), 1024 + 8);
    }

    #[test]
    fn old_rle_repeats_and_errors() {
        let mut out = vec![[0u8; 4]; 300];
        // pixel, repeat 43, repeat (1 << 8): 1 + 43 + 256 = 300
        let data = [10, 20, 30, 130, 1, 1, 1, 43, 1, 1, 1, 1];
        let mut pos = 0;
        assert!(matches!(read_flat_or_old_rle(&data, &mut pos, &mut out), Ok(ScanlineKind::OldRle)));
        assert!(out.iter().all(|p| *p == [10, 20, 30, 130]));
        let mut out = vec![[0u8; 4]; 10];
        let mut pos = 0;
        assert!(matches!(read_flat_or_old_rle(&[1, 1, 1, 5], &mut pos, &mut out), Err(ScanlineError::Corrupt(_))));
        let mut pos = 0;
        assert!(matches!(read_flat_or_old_rle(&[9, 9, 9, 9, 1, 1, 1, 10], &mut pos, &mut out), Err(ScanlineError::Corrupt(_))));
        let mut pos = 0;
        assert!(matches!(read_flat_or_old_rle(&[9, 9, 9, 9, 1, 1], &mut pos, &mut out), Err(ScanlineError::Truncated)));
    }

    #[test]
    fn resolution_strings() {
        let o = |y_major, x_decreasing, y_decreasing| Orientation { y_major, x_decreasing, y_decreasing };
        assert_eq!(parse_resolution("-Y 512 +X 1024"), Some((1024, 512, o(true, false, true))));
        assert_eq!(parse_resolution("+Y 5 -X 7"), Some((7, 5, o(true, true, false))));
        assert_eq!(parse_resolution("+X 7 -Y 5"), Some((7, 5, o(false, false, true))));
        assert_eq!(parse_resolution("-X 7 +Y 5 "), Some((7, 5, o(false, true, false))));
        for bad in ["-Y 5 -Y 7", "Y 5 X 7", "-Y -5 +X 7", "-Y 5 +X", "-Y 5 +X 7 8", "-Z 5 +X 7", "-Y five +X 7"] {
            assert_eq!(parse_resolution(bad), None, "{bad}");
        }
    }

    #[test]
    fn header_errors() {
        let e = decode(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", p(), RgbeConvention::Radiance).unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        let e = decode(b"#?RADIANCE\nFORMAT=16-bit_rgb\n\n-Y 1 +X 1\n\0\0\0\0", p(), RgbeConvention::Radiance).unwrap_err();
        assert!(matches!(e, Error::Unsupported { .. }), "{e:?}");
        let (_, meta) = decode(b"#?RADIANCE\nEXPOSURE=-1\nEXPOSURE=0\n\n-Y 1 +X 1\n\0\0\0\0", p(), RgbeConvention::Radiance).unwrap();
        assert_eq!((meta.exposure, meta.warnings.len()), (None, 1), "{meta:?}");
        assert!(meta.warnings[0].starts_with("EXPOSURE=-1, EXPOSURE=0 ignored"), "{:?}", meta.warnings);
        // A tiny EXPOSURE overflows finite pixels: the header is named, not NaN pixels.
        let e = decode(b"#?RADIANCE\nEXPOSURE=1e-300\n\n-Y 1 +X 2\n\x80\x80\x80\x81\0\0\0\0", p(), RgbeConvention::Radiance).unwrap_err();
        assert!(e.to_string().contains("EXPOSURE=1e-300 in the header scales 1 pixel(s) beyond the float range"), "{e}");
        let (img, _) = decode(b"#?RADIANCE\nEXPOSURE=0.5\n\n-Y 1 +X 1\n\x80\x80\x80\x81", p(), RgbeConvention::Radiance).unwrap();
        assert!(img.data[0][0] > 1.9 && img.data[0][0] < 2.1, "{:?}", img.data[0]);
        let e = decode(b"#?RADIANCE\n\n-Y 0 +X 1\n", p(), RgbeConvention::Radiance).unwrap_err();
        assert!(e.to_string().contains("zero-sized image"), "{e}");
        let e = decode(b"#?RADIANCE\n\n-Y 3 +X 2\n\0\0\0\0", p(), RgbeConvention::Radiance).unwrap_err();
        assert!(e.to_string().contains("at least 4 per scanline"), "{e}");
    }

    #[test]
    fn xyz_white_is_rgb_white() {
        // D65 white (X, Y, Z) = (0.95047, 1, 1.08883) → RGB (1, 1, 1).
        let rgb = xyz_to_rgb([0.95047, 1.0, 1.08883]);
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-4, "{rgb:?}");
        }
    }
}
