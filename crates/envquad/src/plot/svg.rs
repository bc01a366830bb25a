//! The SVG back end: writes a [`Scene`] as a standalone SVG 1.1 document with real
//! `<text>` elements, one `<path>` per drawn series, and `<line>`, `<rect>`, `<circle>`
//! for the rest. Its text names the font the PNG is drawn with (DejaVu Sans, embedded in
//! the library) first, so the two look the same where the viewer has it.

use crate::xml::escape;
use std::fmt::Write;

use super::layout::{Anchor, Cap, Label, Point, Rgb, Scene, Shape, Stroke};
use crate::text::CAP_HEIGHT;

const CLIP_ID: &str = "envquad-plot-frame";

/// The SVG document for `scene`; `title` becomes its `<title>`.
pub(crate) fn to_svg(scene: &Scene, title: &str) -> String {
    let (w, h) = (scene.width, scene.height);
    let f = scene.mapping.frame;
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n");
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" height=\"{h}\" \
         viewBox=\"0 0 {w} {h}\" font-family=\"{}\">",
        crate::text::SVG_FONT_FAMILY
    );
    if !title.is_empty() {
        let _ = writeln!(s, "<title>{}</title>", escape(title));
    }
    let _ = writeln!(
        s,
        "<defs><clipPath id=\"{CLIP_ID}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>",
        num(f.x0),
        num(f.y0),
        num(f.x1 - f.x0),
        num(f.y1 - f.y0)
    );
    let _ = writeln!(
        s,
        "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>"
    );
    for shape in &scene.shapes {
        shape_svg(&mut s, shape);
    }
    s.push_str("</svg>\n");
    s
}

fn shape_svg(s: &mut String, shape: &Shape) {
    let clip = |clipped: bool| {
        if clipped {
            format!(" clip-path=\"url(#{CLIP_ID})\"")
        } else {
            String::new()
        }
    };
    match shape {
        Shape::Box {
            rect,
            fill,
            outline,
        } => {
            let fill = match fill {
                Some((c, a)) if *a < 1.0 => {
                    format!("fill=\"{}\" fill-opacity=\"{}\"", hex(*c), num(*a))
                }
                Some((c, _)) => format!("fill=\"{}\"", hex(*c)),
                None => "fill=\"none\"".to_string(),
            };
            let stroke = outline
                .as_ref()
                .map_or_else(String::new, |st| format!(" {}", stroke_attrs(st)));
            let _ = writeln!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {fill}{stroke} shape-rendering=\"crispEdges\"/>",
                num(rect.x0),
                num(rect.y0),
                num(rect.x1 - rect.x0),
                num(rect.y1 - rect.y0)
            );
        }
        Shape::Segments { segments, stroke } => {
            if segments.is_empty() {
                return;
            }
            // Grid lines, ticks and the frame lie on pixel centres: drawn without
            // anti-aliasing they are one sharp pixel wide.
            let axis_aligned = stroke.cap != Cap::Round && segments.iter().all(|[a, b]| a.0 == b.0 || a.1 == b.1);
            let crisp = if axis_aligned { " shape-rendering=\"crispEdges\"" } else { "" };
            let _ = writeln!(s, "<g fill=\"none\" {}{crisp}>", stroke_attrs(stroke));
            for [a, b] in segments {
                let _ = writeln!(
                    s,
                    "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/>",
                    num(a.0),
                    num(a.1),
                    num(b.0),
                    num(b.1)
                );
            }
            s.push_str("</g>\n");
        }
        Shape::Path {
            runs,
            stroke,
            clipped,
        } => {
            if runs.is_empty() {
                return;
            }
            let d: Vec<String> = runs.iter().map(|r| path_data(r)).collect();
            let join = if stroke.cap == Cap::Round {
                " stroke-linejoin=\"round\""
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "<path d=\"{}\" fill=\"none\" {}{join}{}/>",
                d.join(" "),
                stroke_attrs(stroke),
                clip(*clipped)
            );
        }
        Shape::Markers {
            centers,
            radius,
            color,
            clipped,
        } => {
            if centers.is_empty() {
                return;
            }
            let _ = writeln!(
                s,
                "<g fill=\"{}\" stroke=\"none\"{}>",
                hex(*color),
                clip(*clipped)
            );
            for &(x, y) in centers {
                let _ = writeln!(
                    s,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>",
                    num(x),
                    num(y),
                    num(*radius)
                );
            }
            s.push_str("</g>\n");
        }
        Shape::Text(label) => text_svg(s, label),
    }
}

/// `M x,y L x,y ...`; a single point becomes a zero-length segment (a dot with round caps).
fn path_data(run: &[Point]) -> String {
    let mut d = format!("M{},{}", num(run[0].0), num(run[0].1));
    let rest = if run.len() == 1 { run } else { &run[1..] };
    d.push_str(" L");
    for (i, p) in rest.iter().enumerate() {
        let _ = write!(
            d,
            "{}{},{}",
            if i == 0 { "" } else { " " },
            num(p.0),
            num(p.1)
        );
    }
    d
}

fn stroke_attrs(st: &Stroke) -> String {
    let cap = match st.cap {
        Cap::Butt => "butt",
        Cap::Round => "round",
        Cap::Square => "square",
    };
    let mut a = format!(
        "stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"{cap}\"",
        hex(st.color),
        num(st.width)
    );
    if !st.dash.is_empty() {
        let dash: Vec<String> = st.dash.iter().map(|d| num(*d)).collect();
        let _ = write!(a, " stroke-dasharray=\"{}\"", dash.join(","));
    }
    a
}

fn text_svg(s: &mut String, l: &Label) {
    let fs = l.size;
    let anchor = match l.anchor {
        Anchor::Start => "start",
        Anchor::Middle => "middle",
        Anchor::End => "end",
    };
    // Shift the baseline so the capitals are centred on the label's centre line.
    let shift = num(0.5 * CAP_HEIGHT * fs);
    let common = format!(
        "font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"{}\"",
        num(fs),
        hex(l.color)
    );
    let text = escape(&l.text);
    if l.vertical {
        let _ = writeln!(
            s,
            "<text transform=\"translate({} {}) rotate(-90)\" x=\"0\" y=\"{shift}\" {common}>{text}</text>",
            num(l.x),
            num(l.y)
        );
    } else {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" {common}>{text}</text>",
            num(l.x),
            num(l.y + 0.5 * CAP_HEIGHT * fs)
        );
    }
}

/// A coordinate with at most two decimals and no trailing zeros.
fn num(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let t = format!("{v:.2}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".to_string()
    } else {
        t.to_string()
    }
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(12.345), "12.35");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(path_data(&[(1.0, 2.0)]), "M1,2 L1,2");
        assert_eq!(
            path_data(&[(1.0, 2.0), (3.5, 4.0), (5.0, 6.0)]),
            "M1,2 L3.5,4 5,6"
        );
    }
}
