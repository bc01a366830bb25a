//! Comparison figures: 8-bit panels laid out in a grid, each with a caption above it in
//! DejaVu Sans (embedded, rendered by `resvg`: see `crate::text`).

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

/// Font size of the captions, in pixels.
pub const CAPTION_SIZE: f64 = 16.0;
/// Font size of captions whose lines do not fit their panel at [`CAPTION_SIZE`].
pub const SMALL_CAPTION_SIZE: f64 = 11.0;
/// Baseline-to-baseline distance of caption lines, as a multiple of the font size.
const LINE_SPACING: f64 = 1.25;
const PAD: usize = 6;

/// `text`'s lines as SVG `<text>` elements, the first line's top (its ascent) at `(x0, y0)`.
fn text_svg(out: &mut String, x0: f64, y0: f64, text: &str, size: f64, color: [u8; 3]) {
    use std::fmt::Write;
    let ascent = 0.76 * size;
    for (line_no, line) in text.split('\n').enumerate() {
        let y = y0 + ascent + line_no as f64 * LINE_SPACING * size;
        let _ = writeln!(
            out,
            "<text x=\"{x0:.1}\" y=\"{y:.1}\" font-size=\"{size:.1}\" fill=\"#{:02x}{:02x}{:02x}\" xml:space=\"preserve\">{}</text>",
            color[0],
            color[1],
            color[2],
            crate::xml::escape(line)
        );
    }
}

fn svg_document(width: usize, height: usize, body: &str) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"{}\">\n{body}</svg>\n", crate::text::SVG_FONT_FAMILY)
}

/// Draws `text` (DejaVu Sans, anti-aliased) with the top of its first line at `(x0, y0)`,
/// `size` pixels high; `\n` starts a new line; clipped to the image.
///
/// Errors: [`Error::InvalidArgument`] when `pixels` are not `width × height`.
#[allow(clippy::too_many_arguments)] // a canvas (3), a position (2), the text and its look (3)
pub fn draw_text(pixels: &mut [[u8; 3]], width: usize, height: usize, x0: usize, y0: usize, text: &str, size: f64, color: [u8; 3]) -> Result<()> {
    let mut body = String::new();
    text_svg(&mut body, x0 as f64, y0 as f64, text, size, color);
    crate::text::render_svg_over(&svg_document(width, height, &body), width, height, pixels)
}

/// The height of a caption strip of `lines` lines at font size `size`.
fn label_height(lines: usize, size: f64) -> usize {
    (lines.max(1) as f64 * LINE_SPACING * size).ceil() as usize + PAD
}

/// `label`'s lines broken at spaces into lines at most `max_w` pixels wide at font size
/// `size` (a longer word is cut), so that a caption never runs into the next cell.
fn wrap(label: &str, max_w: f64, size: f64) -> String {
    let fits = |s: &str| crate::text::text_width(s, size) <= max_w;
    let mut out: Vec<String> = Vec::new();
    for line in label.split('\n') {
        let mut current = String::new();
        for word in line.split(' ') {
            let joined = if current.is_empty() { word.to_string() } else { format!("{current} {word}") };
            if fits(&joined) {
                current = joined;
                continue;
            }
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            // The word alone: cut into pieces that fit (at least one character each).
            for ch in word.chars() {
                let longer = format!("{current}{ch}");
                if !current.is_empty() && !fits(&longer) {
                    out.push(std::mem::take(&mut current));
                    current.push(ch);
                } else {
                    current = longer;
                }
            }
        }
        out.push(current);
    }
    out.join("\n")
}

/// Lays `panels` out left to right, `columns` per row, each cell as large as the largest
/// panel with the caption above it, white text on a dark grey background. Captions are drawn
/// at [`CAPTION_SIZE`] when every line fits the panel width, else at [`SMALL_CAPTION_SIZE`],
/// wrapped at spaces to the panel width (`envquad demo --quick`'s panels are 160 pixels wide).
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
    let fits = |size: f64| panels.iter().flat_map(|p| p.label.split('\n')).all(|l| crate::text::text_width(l, size) <= text_w as f64);
    let size = if fits(CAPTION_SIZE) { CAPTION_SIZE } else { SMALL_CAPTION_SIZE };
    let labels: Vec<String> = panels.iter().map(|p| wrap(&p.label, text_w as f64, size)).collect();
    let lines = labels.iter().map(|l| l.split('\n').count()).max().unwrap_or(1);
    let lh = label_height(lines, size);
    let cell_h = panels.iter().map(|p| p.height).max().unwrap_or(1) + lh + PAD;
    let rows = panels.len().div_ceil(columns).max(1);
    let (width, height) = (columns * cell_w + PAD, rows * cell_h + PAD);
    let mut pixels = vec![[40u8, 40, 40]; width * height];
    let mut captions = String::new();
    for (k, p) in panels.iter().enumerate() {
        let (cx, cy) = (PAD + (k % columns) * cell_w, PAD + (k / columns) * cell_h);
        // Each caption clipped to its own text column.
        captions.push_str(&format!("<clipPath id=\"c{k}\"><rect x=\"{cx}\" y=\"{cy}\" width=\"{text_w}\" height=\"{lh}\"/></clipPath><g clip-path=\"url(#c{k})\">\n"));
        text_svg(&mut captions, cx as f64, cy as f64, &labels[k], size, [255, 255, 255]);
        captions.push_str("</g>\n");
        for y in 0..p.height {
            let dst = (cy + lh + y) * width + cx;
            pixels[dst..dst + p.width].copy_from_slice(&p.pixels[y * p.width..(y + 1) * p.width]);
        }
    }
    crate::text::render_svg_over(&svg_document(width, height, &captions), width, height, &mut pixels)?;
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
        draw_text(&mut px, 40, 20, 0, 0, "A", 12.0, [255, 0, 0]).unwrap();
        let lit = px.iter().filter(|p| p[0] > 128).count();
        assert!(lit > 8 && lit < 120, "{lit}");
        // Anti-aliased: partly covered pixels between ink and background.
        assert!(px.iter().any(|p| p[0] > 30 && p[0] < 220), "no grey edge");
        assert!(px.iter().all(|p| p[1] == 0 && p[2] == 0));
        assert!(draw_text(&mut px, 41, 20, 0, 0, "A", 12.0, [255, 0, 0]).is_err());
        let p = Panel { width: 4, height: 3, pixels: vec![[9, 9, 9]; 12], label: "x".into() };
        let f = compose(&[p.clone(), p.clone(), p], 2).unwrap();
        assert_eq!(f.pixels.len(), f.width * f.height);
        assert_eq!(f.pixels.iter().filter(|q| **q == [9, 9, 9]).count(), 36);
        let r = resize(&[[0, 0, 0], [200, 200, 200]], 2, 1, 1, 1).unwrap();
        assert_eq!(r, vec![[100, 100, 100]]);
    }

    #[test]
    fn captions_wrap_to_their_cell_and_never_reach_the_next() {
        let w = |s: &str| crate::text::text_width(s, SMALL_CAPTION_SIZE);
        // Wrapped at spaces to the measured width; a word wider than the line is cut.
        let wrapped = wrap("0.6 s, 113 rays/px, RMSE 7.552e-3", w("0.6 s, 113 rays/px,") + 0.5, SMALL_CAPTION_SIZE);
        assert_eq!(wrapped, "0.6 s, 113 rays/px,\nRMSE 7.552e-3");
        assert_eq!(wrap("randomized QMC (rqmc)\nab", w("QMC (rqmc)") + 0.5, SMALL_CAPTION_SIZE), "randomized\nQMC (rqmc)\nab");
        let cut = wrap("abcdefghijkl x", w("abcde") + 0.5, SMALL_CAPTION_SIZE);
        assert!(cut.lines().count() >= 3 && cut.lines().all(|l| w(l) <= w("abcde") + 0.5), "{cut}");
        assert_eq!(cut.replace(['\n', ' '], ""), "abcdefghijklx");
        // Two 40-pixel panels with long captions: the small size, wrapped, and no caption
        // pixel in the other cell's columns.
        let p = |label: &str| Panel { width: 40, height: 2, pixels: vec![[9, 9, 9]; 80], label: label.into() };
        let f = compose(&[p("aaaaaaaaaaaa bbbb"), p("cccccccccccc")], 2).unwrap();
        let cell_w = 40 + PAD;
        let mut ink = 0;
        for y in 0..f.height {
            for x in 0..f.width {
                let q = f.pixels[y * f.width + x];
                if q != [40, 40, 40] && q != [9, 9, 9] {
                    ink += 1;
                    let col = (x.saturating_sub(PAD)) / cell_w;
                    assert!(x >= PAD + col * cell_w && x < PAD + col * cell_w + 40, "caption pixel at x = {x} outside its cell's text width");
                }
            }
        }
        assert!(ink > 50, "{ink} caption pixels");
        // A caption that fits keeps the large size: a wide panel's figure is one line high.
        let wide = compose(&[Panel { width: 200, height: 2, pixels: vec![[9, 9, 9]; 400], label: "short".into() }], 1).unwrap();
        assert_eq!(wide.height, 2 + label_height(1, CAPTION_SIZE) + 2 * PAD);
    }
}
