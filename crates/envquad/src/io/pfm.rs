//! Portable float maps (`.pfm`): a text header `PF` (RGB) or `Pf` (gray), `width height`,
//! and a scale whose sign gives the byte order (negative: little-endian), then 32-bit
//! floats, rows stored bottom to top.
//!
//! The scale's magnitude multiplies the pixel values when it is not 1, as pbrt-v4 does;
//! almost every writer puts ±1 there.

use std::path::Path;

use crate::error::{Error, Result};
use crate::image::RgbImage;

use super::{check_dimensions, check_writable, write_atomically, FileFormat, ImageMeta};

/// Longest header token accepted (digits of a size or the scale).
const MAX_TOKEN_LEN: usize = 64;

/// What a PFM header says: channels (3 or 1), size, scale, and where the pixel data starts.
pub(crate) struct PfmHeader {
    channels: usize,
    width: usize,
    height: usize,
    scale: f64,
    /// Offset of the first pixel byte in the file.
    pub(crate) data_start: usize,
}

/// Parses the header at the start of `bytes` (the whole file, or a prefix of it: a header
/// parsed from a prefix is the same as from the whole file, since every token ends before
/// the prefix does) and checks the size.
pub(crate) fn parse_header(bytes: &[u8], path: &Path) -> Result<PfmHeader> {
    let channels = match bytes.get(..2) {
        Some(b"PF") => 3usize,
        Some(b"Pf") => 1,
        _ => return Err(Error::format(path, "not a PFM file: it does not start with \"PF\" or \"Pf\"")),
    };
    let mut pos = 2usize;
    let mut token = |what: &str| -> Result<String> {
        while bytes.get(pos).is_some_and(|b| b.is_ascii_whitespace()) {
            pos += 1;
        }
        let start = pos;
        while bytes.get(pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            pos += 1;
            if pos - start > MAX_TOKEN_LEN {
                return Err(Error::format(path, format!("bad PFM header: the {what} is not a number")));
            }
        }
        if start == pos || pos >= bytes.len() {
            return Err(Error::format(path, format!("truncated: the file ends in the PFM header, at the {what}")));
        }
        Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let width_text = token("width")?;
    let height_text = token("height")?;
    let scale_text = token("scale")?;
    let parse_size = |t: &str, what: &str| -> Result<u64> {
        t.parse::<u64>().map_err(|_| Error::format(path, format!("bad PFM header: {what} {t:?} is not a whole number")))
    };
    let width = parse_size(&width_text, "width")?;
    let height = parse_size(&height_text, "height")?;
    let scale: f64 = scale_text
        .parse()
        .ok()
        .filter(|s: &f64| s.is_finite() && *s != 0.0)
        .ok_or_else(|| Error::format(path, format!("bad PFM header: scale {scale_text:?} is not a non-zero number")))?;
    // Exactly one whitespace byte separates the scale from the data.
    let data_start = pos + 1;
    check_dimensions(path, width, height)?;
    Ok(PfmHeader { channels, width: width as usize, height: height as usize, scale, data_start })
}

impl PfmHeader {
    /// Refuses `data_len` bytes of pixel data unless it is exactly what the size needs.
    fn check_data_len(&self, data_len: u64, path: &Path) -> Result<()> {
        let (width, height, channels) = (self.width, self.height, self.channels);
        let expected = width as u64 * height as u64 * channels as u64 * 4;
        if data_len < expected {
            return Err(Error::format(
                path,
                format!(
                    "truncated: a {width}x{height} {} PFM needs {expected} bytes of pixel data, the file has {}",
                    if channels == 3 { "RGB" } else { "gray" },
                    data_len
                ),
            ));
        }
        if data_len > expected {
            return Err(Error::format(
                path,
                format!("{} unexpected bytes after the {expected} bytes of pixel data of a {width}x{height} PFM", data_len - expected),
            ));
        }
        Ok(())
    }

    /// Converts one file row (`width * channels` floats) into an image row.
    fn convert_row(&self, data: &[u8], row: &mut [[f32; 3]]) {
        let little_endian = self.scale < 0.0;
        let factor = self.scale.abs() as f32;
        let value = |i: usize| {
            let b: [u8; 4] = data[4 * i..4 * i + 4].try_into().unwrap();
            let v = if little_endian { f32::from_le_bytes(b) } else { f32::from_be_bytes(b) };
            if factor != 1.0 {
                v * factor
            } else {
                v
            }
        };
        let channels = self.channels;
        for (x, px) in row.iter_mut().enumerate() {
            let i = x * channels;
            *px = if channels == 3 { [value(i), value(i + 1), value(i + 2)] } else { [value(i); 3] };
        }
    }

    fn meta(&self) -> ImageMeta {
        ImageMeta::new(FileFormat::Pfm, if self.channels == 3 { "RGB" } else { "Y" })
    }
}

/// Decodes a PFM file's bytes into RGB rows top first (before the shared post-processing).
pub(crate) fn decode(bytes: &[u8], path: &Path) -> Result<(RgbImage, ImageMeta)> {
    let header = parse_header(bytes, path)?;
    let data = &bytes[header.data_start..];
    header.check_data_len(data.len() as u64, path)?;
    let (width, height) = (header.width, header.height);
    let row_bytes = width * header.channels * 4;
    let mut image = super::alloc_image(path, width, height)?;
    for (y, row) in image.data.chunks_exact_mut(width).enumerate() {
        let file_row = height - 1 - y;
        header.convert_row(&data[file_row * row_bytes..(file_row + 1) * row_bytes], row);
    }
    Ok((image, header.meta()))
}

/// [`decode`] for a file whose `header` was parsed from its first bytes: the pixel rows are
/// read one at a time from `file` (`file_len` bytes in all) straight into the image, so
/// the file's bytes are never all in memory at once.
pub(crate) fn read_rows(mut file: std::fs::File, file_len: u64, header: &PfmHeader, path: &Path) -> Result<(RgbImage, ImageMeta)> {
    use std::io::{BufReader, Read, Seek, SeekFrom};
    header.check_data_len(file_len.saturating_sub(header.data_start as u64), path)?;
    file.seek(SeekFrom::Start(header.data_start as u64)).map_err(|e| Error::io(path, e))?;
    let (width, height) = (header.width, header.height);
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut buf = vec![0u8; width * header.channels * 4];
    let mut image = super::alloc_image(path, width, height)?;
    for row in image.data.chunks_exact_mut(width).rev() {
        reader.read_exact(&mut buf).map_err(|e| Error::io(path, e))?;
        header.convert_row(&buf, row);
    }
    Ok((image, header.meta()))
}

/// Writes `image` as a little-endian RGB PFM (scale `-1`), rows bottom to top as the format
/// requires. Values are written as they are, NaN and infinities included. Written
/// atomically.
pub fn write_pfm(path: &Path, image: &RgbImage) -> Result<()> {
    check_writable(path, image)?;
    let (w, h) = (image.width, image.height);
    let mut bytes = Vec::with_capacity(32 + w * h * 12);
    bytes.extend_from_slice(format!("PF\n{w} {h}\n-1\n").as_bytes());
    for row in image.data.chunks_exact(w).rev() {
        for p in row {
            for v in p {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    write_atomically(path, |out| out.write_all(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("d/x.pfm")
    }

    fn gray_be(w: usize, h: usize, vals: &[f32], scale: &str) -> Vec<u8> {
        let mut b = format!("Pf\n{w} {h}\n{scale}\n").into_bytes();
        for v in vals {
            b.extend_from_slice(&v.to_be_bytes());
        }
        b
    }

    #[test]
    fn gray_big_endian_rows_flipped_and_scaled() {
        // File rows bottom first: [1, 2] is the bottom row.
        let (img, meta) = decode(&gray_be(2, 2, &[1.0, 2.0, 3.0, 4.0], "1.0"), p()).unwrap();
        assert_eq!(img.data, vec![[3.0; 3], [4.0; 3], [1.0; 3], [2.0; 3]]);
        assert_eq!(meta.channels, "Y");
        let (img, _) = decode(&gray_be(2, 1, &[1.0, 2.0], "2.5"), p()).unwrap();
        assert_eq!(img.data, vec![[2.5; 3], [5.0; 3]]);
    }

    #[test]
    fn header_errors() {
        let e = decode(b"PF\n2 2\n", p()).unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        let e = decode(&gray_be(2, 2, &[1.0; 3], "1"), p()).unwrap_err();
        assert!(e.to_string().contains("truncated") && e.to_string().contains("16 bytes"), "{e}");
        let e = decode(&gray_be(2, 1, &[1.0; 3], "1"), p()).unwrap_err();
        assert!(e.to_string().contains("4 unexpected bytes"), "{e}");
        let e = decode(&gray_be(0, 1, &[], "1"), p()).unwrap_err();
        assert!(e.to_string().contains("zero-sized"), "{e}");
        let e = decode(&gray_be(2, 1, &[1.0; 2], "0"), p()).unwrap_err();
        assert!(e.to_string().contains("scale"), "{e}");
        let e = decode(&gray_be(2, 1, &[1.0; 2], "nan"), p()).unwrap_err();
        assert!(e.to_string().contains("scale"), "{e}");
        let e = decode(b"PF\n-2 1\n-1\n\0\0\0\0", p()).unwrap_err();
        assert!(e.to_string().contains("width"), "{e}");
    }
}
