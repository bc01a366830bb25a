//! Text and vector graphics for every picture the library draws (plots, figure captions,
//! the legends of rule pictures): SVG documents rendered to pixels by `resvg`, with one
//! font compiled into the library, DejaVu Sans (`assets/fonts/`, Bitstream Vera and Arev
//! licences, see `assets/README.md`), so the output is the same on every machine and needs
//! no system fonts.
//!
//! - [`text_width`] measures a line of text with the font's advance widths (`ttf-parser`), so
//!   layouts can place labels before anything is drawn;
//! - [`render_svg`] draws an SVG document onto a white canvas, [`render_svg_over`] onto
//!   existing pixels (the SVG's transparent parts leave them as they are). Both are
//!   anti-aliased by `resvg`'s analytic coverage.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use crate::error::{Error, Result};

/// DejaVu Sans 2.37 (Debian's `fonts-dejavu-core`), unmodified.
static FONT_TTF: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The family name of [`FONT_TTF`], the one the renderer resolves.
pub(crate) const FONT_FAMILY: &str = "DejaVu Sans";
/// The `font-family` written into SVG files: the embedded font first, then what another
/// viewer may have instead.
pub(crate) const SVG_FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// Height of DejaVu Sans's capitals, as a fraction of the font size (the top of its "H",
/// 1493 of 2048 units): text whose baseline is `CAP_HEIGHT × size / 2` below a line looks
/// centred on it.
pub(crate) const CAP_HEIGHT: f64 = 1493.0 / 2048.0;

fn font() -> ttf_parser::Face<'static> {
    ttf_parser::Face::parse(FONT_TTF, 0).expect("the embedded DejaVu Sans parses (checked by a test)")
}

/// The advance width of `text` in pixels at a font size of `size_px`: the sum of its
/// glyphs' advances, without kerning (DejaVu Sans's kerning moves a label by a pixel or
/// two). Characters the font lacks count as its `.notdef` box, as they are drawn.
pub(crate) fn text_width(text: &str, size_px: f64) -> f64 {
    static ADVANCES: OnceLock<Vec<f32>> = OnceLock::new();
    // Advances at 1 px for the first 0x2400 code points (Latin, Greek, punctuation,
    // arrows, mathematical operators), looked up once; others are looked up each time.
    const TABLE: u32 = 0x2400;
    let f = font();
    let em = f.units_per_em().max(1) as f32;
    let advance = |c: char| -> f32 {
        let gid = f.glyph_index(c).unwrap_or(ttf_parser::GlyphId(0));
        f.glyph_hor_advance(gid).unwrap_or(0) as f32 / em
    };
    let table = ADVANCES.get_or_init(|| (0..TABLE).map(|u| char::from_u32(u).map_or(0.0, advance)).collect());
    let em: f64 = text
        .chars()
        .map(|c| if (c as u32) < TABLE { table[c as usize] } else { advance(c) } as f64)
        .sum();
    em * size_px
}

/// The parser options: the embedded font only, also as the default and sans-serif family.
fn options() -> &'static usvg::Options<'static> {
    static OPTIONS: OnceLock<usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_source(usvg::fontdb::Source::Binary(Arc::new(FONT_TTF)));
        db.set_sans_serif_family(FONT_FAMILY);
        usvg::Options { font_family: FONT_FAMILY.to_string(), fontdb: Arc::new(db), ..Default::default() }
    })
}

/// Draws the SVG document `svg` (its user units are pixels) onto `pixels`, a row-major
/// `width × height` sRGB image, over what is there.
///
/// Errors: [`Error::InvalidArgument`] when `pixels` do not hold `width × height`, or when
/// `svg` does not parse (the SVG writers of this crate escape their text, so this means a
/// bug).
pub(crate) fn render_svg_over(svg: &str, width: usize, height: usize, pixels: &mut [[u8; 3]]) -> Result<()> {
    if width.checked_mul(height) != Some(pixels.len()) {
        return Err(Error::invalid_argument(format!("cannot draw on a {width}x{height} image that holds {} pixels", pixels.len())));
    }
    if pixels.is_empty() {
        return Ok(());
    }
    let tree = usvg::Tree::from_str(svg, options()).map_err(|e| Error::invalid_argument(format!("cannot draw an SVG picture: {e}")))?;
    let too_large = || Error::invalid_argument(format!("cannot draw a {width}x{height} picture"));
    let (w, h) = (u32::try_from(width).map_err(|_| too_large())?, u32::try_from(height).map_err(|_| too_large())?);
    let mut rgba: Vec<u8> = pixels.iter().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    let mut canvas = tiny_skia::PixmapMut::from_bytes(&mut rgba, w, h).ok_or_else(too_large)?;
    resvg::render(&tree, tiny_skia::Transform::identity(), &mut canvas);
    // Opaque pixels stay opaque under source-over, so premultiplied RGBA is plain RGB.
    for (p, q) in pixels.iter_mut().zip(rgba.chunks_exact(4)) {
        *p = [q[0], q[1], q[2]];
    }
    Ok(())
}

/// Draws `svg` onto a white `width × height` canvas: row-major sRGB pixels, row 0 at the
/// top. Errors as [`render_svg_over`].
pub(crate) fn render_svg(svg: &str, width: usize, height: usize) -> Result<Vec<[u8; 3]>> {
    let n = width.checked_mul(height).ok_or_else(|| Error::invalid_argument(format!("cannot draw a {width}x{height} picture")))?;
    let mut pixels = vec![[255u8; 3]; n];
    render_svg_over(svg, width, height, &mut pixels)?;
    Ok(pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_measures_proportionally() {
        let f = font();
        assert!(['‖', '√', 'σ', '×', '≤', '…', '⁻', '⁵'].iter().all(|&c| f.glyph_index(c).is_some()));
        let h = f.glyph_bounding_box(f.glyph_index('H').unwrap()).unwrap();
        assert_eq!((h.y_min, h.y_max as f64 / f.units_per_em() as f64), (0, CAP_HEIGHT));
        // DejaVu Sans at 2048 units per em: 'i' advances 569 units, 'W' 2025, a space 651.
        assert!((text_width("i", 2048.0) - 569.0).abs() < 0.5, "{}", text_width("i", 2048.0));
        assert!((text_width("W", 2048.0) - 2025.0).abs() < 0.5, "{}", text_width("W", 2048.0));
        assert!(text_width("iiii", 10.0) < text_width("WWWW", 10.0) / 2.0);
        assert!((text_width("ab", 13.0) - text_width("a", 13.0) - text_width("b", 13.0)).abs() < 1e-9);
        assert_eq!(text_width("", 13.0), 0.0);
        // Beyond the table: a CJK character the font lacks counts as .notdef.
        assert!(text_width("\u{4E2D}", 10.0) > 0.0);
    }

    #[test]
    fn text_renders_as_antialiased_ink_where_it_is_placed() {
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"30\"><text x=\"4\" y=\"20\" font-family=\"{SVG_FONT_FAMILY}\" font-size=\"16\">max ‖B_i‖</text></svg>"
        );
        let px = render_svg(&svg, 120, 30).unwrap();
        let dark = |p: &[u8; 3]| p[0] < 128;
        let ink: Vec<usize> = (0..px.len()).filter(|&i| dark(&px[i])).collect();
        assert!(ink.len() > 60, "{} dark pixels", ink.len());
        let right = ink.iter().map(|i| i % 120).max().unwrap();
        let expected = 4.0 + text_width("max ‖B_i‖", 16.0);
        assert!((right as f64 - expected).abs() < 4.0, "ink ends at {right}, advance ends at {expected}");
        // Grey levels between ink and paper: anti-aliased.
        assert!(px.iter().filter(|p| p[0] > 40 && p[0] < 215).count() > 20);
        // Drawing over pixels keeps what the SVG leaves transparent.
        let mut red = vec![[200u8, 0, 0]; 120 * 30];
        render_svg_over(&svg, 120, 30, &mut red).unwrap();
        assert_eq!(red[0], [200, 0, 0]);
        assert!(red.iter().filter(|p| p[0] < 60).count() > 30);
        assert!(matches!(render_svg_over(&svg, 2, 2, &mut red), Err(Error::InvalidArgument(_))));
        assert!(matches!(render_svg("<svg", 4, 4), Err(Error::InvalidArgument(_))));
        assert!(render_svg(&svg, 0, 7).unwrap().is_empty());
    }
}
