//! Line plots of measurements, as SVG and as PNG: what `envquad compare` draws (the
//! largest weight, decentration, irradiance error and build time against N, usually on
//! log–log axes with `O(1/N)` and `O(1/√N)` guide lines, and curves over iterations).
//!
//! A [`Plot`] is plain data: a title, axis labels, a [`Scale`] per axis and a list of
//! [`Series`], each drawn in a [`Style`]. [`Plot::to_svg`] and [`Plot::to_rgb8`] render
//! it; [`Plot::write_svg`] and [`Plot::write_png`] write it to a file atomically.
//!
//! What a plot shows, like matplotlib's defaults:
//! - Axis ranges cover every drawable point of every series (guides included), padded by
//!   5%; points with a non-finite coordinate, or a non-positive one on a log axis, are
//!   skipped and break the line. Log ranges end on `m × 10^k`.
//! - Ticks: 1-2-5 steps on linear axes (4 to 8 of them where the labels fit); decades on
//!   log axes, with minor ticks at 2..9 × 10^k over a few decades, and 1-2-5 or 1..9
//!   multiples when the range holds fewer than three decades. Labels are compact
//!   (`0.01`, `1000`, `1e-5`, `2.5e6`); light grid lines at the major ticks.
//! - Data series take colours from Okabe & Ito's colour-blind-safe palette, in order;
//!   guides are thinner grey dashed lines (each guide its own dash pattern), drawn under
//!   the data.
//! - A legend lists the named series inside the frame, in the first corner (top-right,
//!   top-left, bottom-right, bottom-left) or edge middle that hides no line, guide or
//!   marker; where each would, outside the frame on the right.
//! - Text is DejaVu Sans, embedded in the library: 13 px tick labels, 14 px axis labels,
//!   a 17 px title on an 800 × 560 plot, scaled with the plot's size; a title too wide
//!   for the plot shrinks, then ends in "…".
//!
//! Layout (files in `plot/`):
//! - `axis.rs`: ranges, ticks and tick labels of one axis;
//! - `layout.rs`: the whole plot as a list of shapes in pixels (frame, grid, ticks,
//!   text, series, legend), text measured with the embedded font;
//! - `legend.rs`: the legend box and where it goes;
//! - `svg.rs`: that list as SVG 1.1 with real `<text>`.
//!
//! The PNG is that SVG document rendered by `resvg` (`crate::text`), so the two files
//! show the same picture, anti-aliased, with proportional text.
//!
//! Bad input never panics: no series, no drawable point, a single point or equal values
//! give a valid plot with axes over a sensible range.
//!
//! ```
//! use envquad::plot::{Plot, Scale, Series, Style};
//!
//! let ns = [16.0, 64.0, 256.0, 1024.0];
//! let mut plot = Plot::new("Largest weight", "N", "max B_i / sum B_i", Scale::Log10, Scale::Log10);
//! plot.series.push(Series::new("lloyd", ns.iter().map(|&n| (n, 1.5 / n)).collect(), Style::LineMarkers));
//! plot.series.push(Series::new("O(1/N)", vec![(16.0, 1.0 / 16.0), (1024.0, 1.0 / 1024.0)], Style::Guide));
//! let svg = plot.to_svg();
//! assert!(svg.contains("<path") && svg.contains(">lloyd</text>"));
//! let (w, h, pixels) = plot.to_rgb8()?;
//! assert_eq!((w, h, pixels.len()), (800, 560, 800 * 560));
//! # let dir = tempfile::tempdir()?;
//! plot.write_png(&dir.path().join("max_weight.png"))?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod axis;
mod layout;
mod legend;
mod svg;

use std::path::Path;

pub use self::axis::Scale;

use crate::error::Result;
use crate::io::{write_atomically, write_png_rgb8};

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Style {
    /// A solid line with a filled circle at each point.
    LineMarkers,
    /// A solid line.
    Line,
    /// A reference line such as `O(1/N)`: thin, grey, dashed, under the data, in the legend.
    Guide,
}

/// One named curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry; an empty name leaves the series out of the legend.
    pub name: String,
    /// `(x, y)` in data units, drawn in this order. Points an axis cannot show (NaN,
    /// infinite, or `<= 0` on a log axis) are skipped and break the line.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
}

impl Series {
    /// A series named `name`.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Series {
        Series {
            name: name.into(),
            points,
            style,
        }
    }
}

/// A line plot: axes, labels and series. Plain data; render it with [`Plot::to_svg`] or
/// [`Plot::to_rgb8`].
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// Centred above the frame; empty for none.
    pub title: String,
    /// Below the x axis; empty for none.
    pub x_label: String,
    /// Left of the y axis, reading upward; empty for none.
    pub y_label: String,
    /// The x axis's scale.
    pub x_scale: Scale,
    /// The y axis's scale.
    pub y_scale: Scale,
    /// The curves, drawn in order (guides first, under the data).
    pub series: Vec<Series>,
    /// Image width in pixels (SVG user units). Text sizes scale with the smaller of
    /// width / 800 and height / 560 (between 0.6 and 2 times their nominal sizes).
    pub width: u32,
    /// Image height in pixels (SVG user units).
    pub height: u32,
}

impl Plot {
    /// A plot with no series, 800 × 560 pixels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_scale: Scale,
        y_scale: Scale,
    ) -> Plot {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale,
            y_scale,
            series: Vec::new(),
            width: 800,
            height: 560,
        }
    }

    /// The plot as a standalone SVG 1.1 document.
    pub fn to_svg(&self) -> String {
        svg::to_svg(&layout::layout(self), &self.title)
    }

    /// The plot as 8-bit sRGB pixels: `(width, height, pixels)`, row-major, row 0 at the
    /// top: [`Plot::to_svg`] rendered with the embedded font.
    ///
    /// Errors: [`crate::Error::InvalidArgument`] for a plot too large to draw (more than
    /// `u32::MAX` pixels a side, or more pixels than memory holds).
    pub fn to_rgb8(&self) -> Result<(usize, usize, Vec<[u8; 3]>)> {
        let (w, h) = (self.width as usize, self.height as usize);
        Ok((w, h, crate::text::render_svg(&self.to_svg(), w, h)?))
    }

    /// Writes [`Plot::to_svg`] to `path`, atomically. Errors: [`crate::Error::Io`].
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let svg = self.to_svg();
        write_atomically(path, |w| w.write_all(svg.as_bytes()))
    }

    /// Writes [`Plot::to_rgb8`] to `path` as a PNG, atomically. Errors:
    /// [`crate::Error::InvalidArgument`] for a zero width or height, [`crate::Error::Io`].
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let (w, h, pixels) = self.to_rgb8()?;
        write_png_rgb8(path, w, h, &pixels)
    }
}

#[cfg(test)]
mod tests;
