//! The legend: a box listing each named series with a sample of its line and marker,
//! placed where it hides no data. Inside the frame it tries the four corners, then the
//! middles of the top, bottom, right and left edges; when each of those would cover a line,
//! a guide or a marker, it goes outside the frame on the right (matplotlib's `loc="best"`
//! followed by `bbox_to_anchor` outside the axes).

use super::layout::{ellipsize, snap, text_width, Anchor, Cap, Label, Look, Mapping, Rect, Rgb, SeriesShapes, Shape, Stroke, TextSizes, BLACK, LINE_HEIGHT, MARKER_RADIUS};
use super::Plot;

const LEGEND_EDGE: Rgb = [200, 200, 200];
/// Distance from the frame, in pixels.
pub(crate) const LEGEND_INSET: f64 = 8.0;
/// Padding inside the box, and between sample and text.
const LEGEND_PAD: f64 = 8.0;
/// Length of the line sample.
const LEGEND_SAMPLE: f64 = 30.0;
/// Free space kept around the drawn data, in pixels: a line or marker closer than this to
/// the box counts as covered.
const CLEARANCE: f64 = 3.0;

/// Where the legend may go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LegendPlace {
    /// Inside the frame, where it hides nothing (or, failing that, least).
    Inside,
    /// Right of the frame, level with its top.
    Outside,
}

/// The legend's box and its shapes.
pub(crate) struct Legend {
    pub rect: Rect,
    pub shapes: Vec<Shape>,
    /// For an inside legend that covers some data: the width to keep free right of the
    /// frame to put it outside instead.
    pub wants_outside: Option<f64>,
}

/// A box listing every named series; `None` when no series has a name.
pub(crate) fn legend(plot: &Plot, m: &Mapping, series: &SeriesShapes, sizes: &TextSizes, place: LegendPlace) -> Option<Legend> {
    let entries: Vec<usize> = (0..plot.series.len()).filter(|&i| !plot.series[i].name.is_empty()).collect();
    if entries.is_empty() {
        return None;
    }
    let size = sizes.legend;
    let row_h = LINE_HEIGHT * size;
    // Names longer than half the plot are cut, so the box always fits.
    let max_text = (0.5 * plot.width as f64 - LEGEND_SAMPLE - 3.0 * LEGEND_PAD).max(size);
    let names: Vec<String> = entries.iter().map(|&i| ellipsize(&plot.series[i].name, size, max_text)).collect();
    let text_w = names.iter().map(|n| text_width(n, size)).fold(0.0, f64::max);
    let bw = (LEGEND_PAD + LEGEND_SAMPLE + LEGEND_PAD + text_w + LEGEND_PAD).ceil();
    let bh = (2.0 * LEGEND_PAD + entries.len() as f64 * row_h).ceil();
    let f = m.frame;
    let (x, y, wants_outside) = match place {
        LegendPlace::Outside => (f.x1 + LEGEND_INSET + 4.0, f.y0, None),
        LegendPlace::Inside => {
            let (l, r) = (f.x0 + LEGEND_INSET, f.x1 - LEGEND_INSET - bw);
            let (t, b) = (f.y0 + LEGEND_INSET, f.y1 - LEGEND_INSET - bh);
            let (cx, cy) = (0.5 * (l + r), 0.5 * (t + b));
            let candidates = [(r, t), (l, t), (r, b), (l, b), (cx, t), (cx, b), (r, cy), (l, cy)];
            let scored: Vec<(f64, (f64, f64))> = candidates.iter().map(|&(x, y)| (overlap(&Rect { x0: x, y0: y, x1: x + bw, y1: y + bh }, &series.looks), (x, y))).collect();
            match scored.iter().find(|(s, _)| *s == 0.0) {
                Some(&(_, (x, y))) => (x, y, None),
                None => {
                    // The least covered place, for when the plot is too narrow to go outside.
                    let best = scored.iter().fold(scored[0], |a, &b| if b.0 < a.0 { b } else { a });
                    (best.1 .0, best.1 .1, Some(bw + 2.0 * LEGEND_INSET + 4.0))
                }
            }
        }
    };
    let (x, y) = (snap(x), snap(y));
    let rect = Rect { x0: x, y0: y, x1: x + bw, y1: y + bh };
    let mut shapes = vec![Shape::Box { rect, fill: Some(([255, 255, 255], 0.9)), outline: Some(Stroke::solid(LEGEND_EDGE, 1.0, Cap::Square)) }];
    for (row, (&i, name)) in entries.iter().zip(&names).enumerate() {
        let Look { stroke, markers, .. } = &series.looks[i];
        let cy = (y + LEGEND_PAD + (row as f64 + 0.5) * row_h).round();
        let (sx0, sx1) = (x + LEGEND_PAD, x + LEGEND_PAD + LEGEND_SAMPLE);
        shapes.push(Shape::Segments { segments: vec![[(sx0, cy), (sx1, cy)]], stroke: stroke.clone() });
        if *markers {
            shapes.push(Shape::Markers { centers: vec![(0.5 * (sx0 + sx1), cy)], radius: MARKER_RADIUS, color: stroke.color, clipped: false });
        }
        shapes.push(Shape::Text(Label { x: (sx1 + LEGEND_PAD).round(), y: cy, text: name.clone(), size, anchor: Anchor::Start, vertical: false, color: BLACK }));
    }
    Some(Legend { rect, shapes, wants_outside })
}

/// How much of the drawn series `rect` would hide: line samples every 2 px (guides count
/// a quarter) plus 4 per marker, each within [`CLEARANCE`] of the box.
pub(crate) fn overlap(rect: &Rect, looks: &[Look]) -> f64 {
    let mut score = 0.0;
    for look in looks {
        let weight = if look.guide { 0.25 } else { 1.0 };
        for run in &look.runs {
            for seg in run.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let n = ((b.0 - a.0).hypot(b.1 - a.1) / 2.0).ceil().clamp(1.0, 10_000.0) as usize;
                for k in 0..=n {
                    let t = k as f64 / n as f64;
                    if rect.contains((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), CLEARANCE + 0.5 * look.stroke.width) {
                        score += weight;
                    }
                }
            }
            if look.markers {
                score += 4.0 * run.iter().filter(|&&p| rect.contains(p, MARKER_RADIUS + CLEARANCE)).count() as f64;
            } else if run.len() == 1 && rect.contains(run[0], CLEARANCE) {
                score += weight;
            }
        }
    }
    score
}
