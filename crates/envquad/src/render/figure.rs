//! Comparison figures: 8-bit panels laid out in a grid, each with a text label above it,
//! drawn with the public-domain 8×8 bitmap font of the `font8x8` crate.

use crate::error::{Error, Result};

/// An 8-bit sRGB picture with a caption.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major pixels, row 0 at the top.
    pub pixels: Vec<[u8; 3]>,
    /// The caption; `\n` starts a new line.
    pub label: String,
}

/// A finished figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major pixels.
    pub pixels: Vec<[u8; 3]>,
}

/// Pixels per font pixel of the captions.
pub const LABEL_SCALE: usize = 2;
const PAD: usize = 6;

/// Draws `text` with its top-left corner at `(x0, y0)`, each font pixel a `scale × scale`
/// block; characters outside printable ASCII draw as `?`; clipped to the image.
#[allow(clippy::too_many_arguments)] // a canvas (3), a position (2), the text and its look (3)
pub fn draw_text(pixels: &mut [[u8; 3]], width: usize, height: usize, x0: usize, y0: usize, text: &str, scale: usize, color: [u8; 3]) {
    for (line_no, line) in text.split('\n').enumerate() {
        let y_line = y0 + line_no * 10 * scale;
        for (i, ch) in line.chars().enumerate() {
            let code = if (' '..='~').contains(&ch) { ch as usize } else { '?' as usize };
            let glyph = font8x8::legacy::BASIC_LEGACY[code];
            for (gy, bits) in glyph.iter().enumerate() {
                for gx in 0..8 {
                    if bits >> gx & 1 == 0 {
                        continue;
                    }
                    for sy in 0..scale {
                        for sx in 0..scale {
                            let x = x0 + (i * 8 + gx) * scale + sx;
                            let y = y_line + gy * scale + sy;
                            if x < width && y < height {
                                pixels[y * width + x] = color;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The height of a caption strip of `lines` lines at `scale`.
fn label_height(lines: usize, scale: usize) -> usize {
    lines.max(1) * 10 * scale + PAD
}

/// `label`'s lines broken at spaces into lines of at most `max_chars` characters (a longer
/// word is cut), so that a caption never runs into the next cell.
fn wrap(label: &str, max_chars: usize) -> String {
    let max_chars = max_chars.max(1);
    let mut out: Vec<String> = Vec::new();
    for line in label.split('\n') {
        let mut current = String::new();
        for word in line.split(' ') {
            let needed = if current.is_empty() { word.chars().count() } else { current.chars().count() + 1 + word.chars().count() };
            if needed <= max_chars {
                if !current.is_empty() {
                    current.push(' ');
                }
                current.push_str(word);
                continue;
            }
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            let chars: Vec<char> = word.chars().collect();
            for (k, piece) in chars.chunks(max_chars).enumerate() {
                if k > 0 {
                    out.push(std::mem::take(&mut current));
                }
                current = piece.iter().collect();
            }
        }
        out.push(current);
    }
    out.join("\n")
}

/// Lays `panels` out left to right, `columns` per row, each cell as large as the largest
/// panel with the caption above it, white text on a dark grey background. Captions are drawn
/// at [`LABEL_SCALE`] when every line fits the panel width, else at half that, wrapped at
/// spaces to the panel width (`envquad demo --quick`'s panels are 160 pixels wide).
///
/// Errors: [`Error::InvalidArgument`] naming the panel when its `pixels` are not
/// `width × height` (the fields are public).
pub fn compose(panels: &[Panel], columns: usize) -> Result<Figure> {
    if let Some((k, p)) = panels.iter().enumerate().find(|(_, p)| p.width.checked_mul(p.height) != Some(p.pixels.len())) {
        return Err(Error::invalid_argument(format!("figure panel {k} ({:?}) is {}x{} but holds {} pixels", p.label, p.width, p.height, p.pixels.len())));
    }
    let columns = columns.clamp(1, panels.len().max(1));
    let text_w = panels.iter().map(|p| p.width).max().unwrap_or(1);
    let cell_w = text_w + PAD;
    let fits = |scale: usize| panels.iter().flat_map(|p| p.label.split('\n')).all(|l| l.chars().count() * 8 * scale <= text_w);
    let scale = if fits(LABEL_SCALE) { LABEL_SCALE } else { 1 };
    let labels: Vec<String> = panels.iter().map(|p| wrap(&p.label, text_w / (8 * scale))).collect();
    let lines = labels.iter().map(|l| l.split('\n').count()).max().unwrap_or(1);
    let lh = label_height(lines, scale);
    let cell_h = panels.iter().map(|p| p.height).max().unwrap_or(1) + lh + PAD;
    let rows = panels.len().div_ceil(columns).max(1);
    let (width, height) = (columns * cell_w + PAD, rows * cell_h + PAD);
    let mut pixels = vec![[40u8, 40, 40]; width * height];
    for (k, p) in panels.iter().enumerate() {
        let (cx, cy) = (PAD + (k % columns) * cell_w, PAD + (k / columns) * cell_h);
        draw_text(&mut pixels, width, height, cx, cy, &labels[k], scale, [255, 255, 255]);
        for y in 0..p.height {
            let dst = (cy + lh + y) * width + cx;
            pixels[dst..dst + p.width].copy_from_slice(&p.pixels[y * p.width..(y + 1) * p.width]);
        }
    }
    Ok(Figure { width, height, pixels })
}

/// Box-filtered downscale (or nearest-pixel upscale) of the `width × height` 8-bit `pixels`
/// to `w × h` (an empty result when either is 0).
///
/// Errors: [`Error::InvalidArgument`] when `pixels` are not `width × height`, or when that is
/// an empty image and `w × h` is not (there is nothing to scale up).
pub fn resize(pixels: &[[u8; 3]], width: usize, height: usize, w: usize, h: usize) -> Result<Vec<[u8; 3]>> {
    if width.checked_mul(height) != Some(pixels.len()) {
        return Err(Error::invalid_argument(format!("cannot resize a {width}x{height} image that holds {} pixels", pixels.len())));
    }
    let n_out = w.checked_mul(h).ok_or_else(|| Error::invalid_argument(format!("cannot resize an image to {w}x{h} pixels")))?;
    if pixels.is_empty() && n_out > 0 {
        return Err(Error::invalid_argument(format!("cannot resize a {width}x{height} image to {w}x{h}: it has no pixels")));
    }
    let mut out = vec![[0u8; 3]; n_out];
    for y in 0..h {
        let (y0, y1) = (y * height / h, ((y + 1) * height / h).max(y * height / h + 1).min(height));
        for x in 0..w {
            let (x0, x1) = (x * width / w, ((x + 1) * width / w).max(x * width / w + 1).min(width));
            let mut acc = [0u32; 3];
            for yy in y0..y1 {
                for xx in x0..x1 {
                    for c in 0..3 {
                        acc[c] += pixels[yy * width + xx][c] as u32;
                    }
                }
            }
            let n = ((y1 - y0) * (x1 - x0)) as u32;
            out[y * w + x] = acc.map(|v| ((v + n / 2) / n) as u8);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_marks_pixels_and_compose_places_panels() {
        let mut px = vec![[0u8; 3]; 40 * 20];
        draw_text(&mut px, 40, 20, 0, 0, "A", 1, [255, 0, 0]);
        let lit = px.iter().filter(|p| p[0] == 255).count();
        assert!(lit > 8 && lit < 64, "{lit}");
        let p = Panel { width: 4, height: 3, pixels: vec![[9, 9, 9]; 12], label: "x".into() };
        let f = compose(&[p.clone(), p.clone(), p], 2).unwrap();
        assert_eq!(f.pixels.len(), f.width * f.height);
        assert_eq!(f.pixels.iter().filter(|q| **q == [9, 9, 9]).count(), 36);
        let r = resize(&[[0, 0, 0], [200, 200, 200]], 2, 1, 1, 1).unwrap();
        assert_eq!(r, vec![[100, 100, 100]]);
    }

    #[test]
    fn captions_wrap_to_their_cell_and_never_reach_the_next() {
        assert_eq!(wrap("0.6 s, 113 rays/px, RMSE 7.552e-3", 20), "0.6 s, 113 rays/px,\nRMSE 7.552e-3");
        assert_eq!(wrap("randomized QMC (rqmc)\nab", 10), "randomized\nQMC (rqmc)\nab");
        assert_eq!(wrap("abcdefghijkl x", 5), "abcde\nfghij\nkl x");
        // Two 40-pixel panels with long captions: scale 1, wrapped, and no caption pixel in the
        // other cell's columns.
        let p = |label: &str| Panel { width: 40, height: 2, pixels: vec![[9, 9, 9]; 80], label: label.into() };
        let f = compose(&[p("aaaaaaaaaaaa bbbb"), p("cccccccccccc")], 2).unwrap();
        let cell_w = 40 + PAD;
        for y in 0..f.height {
            for x in 0..f.width {
                if f.pixels[y * f.width + x] == [255, 255, 255] {
                    let col = (x.saturating_sub(PAD)) / cell_w;
                    assert!(x >= PAD + col * cell_w && x < PAD + col * cell_w + 40, "caption pixel at x = {x} outside its cell's text width");
                }
            }
        }
        // A caption that fits keeps the large scale: a wide panel's figure is as before.
        let wide = compose(&[Panel { width: 200, height: 2, pixels: vec![[9, 9, 9]; 400], label: "short".into() }], 1).unwrap();
        assert_eq!(wide.height, 2 + label_height(1, LABEL_SCALE) + 2 * PAD);
    }
}
