//! Tests of the whole plot: layout, both back ends, files, degenerate inputs.

use super::layout::{layout, text_width, Label, Rect, Scene, Shape, PALETTE};
use super::*;

/// The text labels of a scene.
fn labels(scene: &Scene) -> Vec<&Label> {
    scene.shapes.iter().filter_map(|s| if let Shape::Text(l) = s { Some(l) } else { None }).collect()
}

/// Whether two colours differ by at most `tol` in every channel.
fn near(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= tol)
}

fn log_log() -> Plot {
    let ns = [16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0];
    let mut plot = Plot::new(
        "Largest weight against N",
        "N (directions)",
        "max weight / total",
        Scale::Log10,
        Scale::Log10,
    );
    plot.series.push(Series::new(
        "O(1/N)",
        vec![(16.0, 2.0 / 16.0), (1024.0, 2.0 / 1024.0)],
        Style::Guide,
    ));
    plot.series.push(Series::new(
        "O(1/√N)",
        vec![(16.0, 0.5 / 4.0), (1024.0, 0.5 / 32.0)],
        Style::Guide,
    ));
    plot.series.push(Series::new(
        "Lloyd",
        ns.iter().map(|&n| (n, 1.7 / n)).collect(),
        Style::LineMarkers,
    ));
    plot.series.push(Series::new(
        "median cut",
        ns.iter().map(|&n| (n, 5.0 / n.powf(0.8))).collect(),
        Style::LineMarkers,
    ));
    plot
}

fn pixel(img: &(usize, usize, Vec<[u8; 3]>), (x, y): (f64, f64)) -> [u8; 3] {
    img.2[y.floor() as usize * img.0 + x.floor() as usize]
}

#[test]
fn data_to_pixel_mapping_is_monotone_and_inside_the_frame() {
    let plot = log_log();
    let scene = layout(&plot);
    let (m, f) = (scene.mapping, scene.mapping.frame);
    assert!(
        f.x0 > 0.0 && f.y0 > 0.0 && f.x1 < plot.width as f64 && f.y1 < plot.height as f64,
        "{f:?}"
    );
    let pts: Vec<(f64, f64)> = plot.series[2].points.iter().map(|&p| m.to_px(p)).collect();
    for w in pts.windows(2) {
        assert!(
            w[1].0 > w[0].0 && w[1].1 > w[0].1,
            "x grows to the right, decreasing y goes down: {w:?}"
        );
    }
    for s in &plot.series {
        for &p in &s.points {
            let (x, y) = m.to_px(p);
            assert!(
                x > f.x0 && x < f.x1 && y > f.y0 && y < f.y1,
                "{p:?} -> {:?} outside {f:?}",
                (x, y)
            );
        }
    }
    let lin = Plot::new("", "", "", Scale::Linear, Scale::Linear);
    let mut lin = lin;
    lin.series.push(Series::new(
        "a",
        vec![(-3.0, 10.0), (0.0, -5.0), (7.0, 2.0)],
        Style::Line,
    ));
    let m = layout(&lin).mapping;
    assert!(
        m.to_px((-3.0, 0.0)).0 < m.to_px((0.0, 0.0)).0
            && m.to_px((0.0, 0.0)).0 < m.to_px((7.0, 0.0)).0
    );
    assert!(
        m.to_px((0.0, -5.0)).1 > m.to_px((0.0, 2.0)).1
            && m.to_px((0.0, 2.0)).1 > m.to_px((0.0, 10.0)).1
    );
}

#[test]
fn png_marker_at_a_data_point_has_the_series_colour() {
    let plot = log_log();
    let scene = layout(&plot);
    let img = plot.to_rgb8().unwrap();
    assert_eq!((img.0, img.1, img.2.len()), (800, 560, 800 * 560));
    for (series, colour) in [(2, PALETTE[0]), (3, PALETTE[1])] {
        for &p in &plot.series[series].points {
            let at = scene.mapping.to_px(p);
            assert!(near(pixel(&img, at), colour, 2), "series {series} point {p:?} at pixel {at:?}: {:?}", pixel(&img, at));
        }
    }
    // The background is white and the frame black.
    assert_eq!(img.2[0], [255, 255, 255]);
    let f = scene.mapping.frame;
    for at in [(f.x0, 0.5 * (f.y0 + f.y1)), (0.5 * (f.x0 + f.x1), f.y1)] {
        assert!(near(pixel(&img, at), [0, 0, 0], 2), "frame at {at:?}: {:?}", pixel(&img, at));
    }
    // Anti-aliased: the image holds many levels of grey and colour, not just the palette.
    let mut levels: Vec<[u8; 3]> = img.2.clone();
    levels.sort_unstable();
    levels.dedup();
    assert!(levels.len() > 200, "{} distinct colours", levels.len());
}

#[test]
fn png_y_label_is_rotated() {
    let mut plot = Plot::new("", "", "a long label", Scale::Linear, Scale::Linear);
    plot.series
        .push(Series::new("", vec![(0.0, 0.0), (1.0, 1.0)], Style::Line));
    let (w, _, px) = plot.to_rgb8().unwrap();
    // Dark pixels in the left margin, left of the tick labels, come from the y label only.
    let dark: Vec<(usize, usize)> = (0..560)
        .flat_map(|y| (0..32).map(move |x| (x, y)))
        .filter(|&(x, y)| px[y * w + x][0] < 128)
        .collect();
    let (xs, ys): (Vec<usize>, Vec<usize>) = dark.iter().copied().unzip();
    let width = xs.iter().max().unwrap() - xs.iter().min().unwrap() + 1;
    let height = ys.iter().max().unwrap() - ys.iter().min().unwrap() + 1;
    // Proportional text: the label's ink runs as long as its measured advance (14 px font).
    let advance = text_width("a long label", 14.0);
    assert!(width <= 16 && (height as f64 - advance).abs() < 6.0, "label box {width}x{height}, advance {advance}");
}

#[test]
fn svg_has_one_path_per_series_escaped_text_and_the_same_frame() {
    let mut plot = log_log();
    plot.series[3].name = "a<b & c".into();
    plot.title = "x < y & \"z\"".into();
    let svg = plot.to_svg();
    assert!(
        svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"),
        "{svg}"
    );
    assert_eq!(svg.matches("<path ").count(), plot.series.len(), "{svg}");
    assert!(svg.contains(">a&lt;b &amp; c</text>"), "{svg}");
    assert!(svg.contains("x &lt; y &amp; &quot;z&quot;"), "{svg}");
    assert!(!svg.contains("a<b") && !svg.contains("x < y"), "{svg}");
    assert!(svg.contains("font-family=\"DejaVu Sans, Verdana, Arial, sans-serif\""));
    for label in [
        "10",
        "100",
        "1000",
        "N (directions)",
        "max weight / total",
        "O(1/√N)",
    ] {
        assert!(
            svg.contains(&format!(">{label}</text>")),
            "missing label {label}"
        );
    }
    let f = layout(&plot).mapping.frame;
    assert!(
        svg.contains(&format!("<rect x=\"{}\" y=\"{}\"", f.x0, f.y0)),
        "frame {f:?} not in {svg}"
    );
    // Guides are dashed and drawn before (under) the data.
    let first_dash = svg.find("stroke-dasharray").unwrap();
    let first_data = svg
        .find(&format!(
            "stroke=\"#{:02x}{:02x}{:02x}\"",
            PALETTE[0][0], PALETTE[0][1], PALETTE[0][2]
        ))
        .unwrap();
    assert!(first_dash < first_data);
}

#[test]
fn nan_and_non_positive_points_break_the_line() {
    let mut plot = Plot::new("t", "x", "y", Scale::Linear, Scale::Log10);
    let pts = vec![
        (1.0, 1.0),
        (2.0, 2.0),
        (3.0, f64::NAN),
        (4.0, 3.0),
        (5.0, -1.0),
        (6.0, 0.0),
        (7.0, 4.0),
        (8.0, 5.0),
    ];
    plot.series.push(Series::new("s", pts, Style::LineMarkers));
    let scene = layout(&plot);
    let runs = scene.shapes.iter().find_map(|s| match s {
        Shape::Path { runs, .. } => Some(runs.clone()),
        _ => None,
    });
    let lens: Vec<usize> = runs.unwrap().iter().map(Vec::len).collect();
    assert_eq!(lens, [2, 1, 2]);
    assert!(
        scene.mapping.y.lo > 0.0 && scene.mapping.y.lo <= 1.0 && scene.mapping.y.hi >= 5.0,
        "{:?}",
        scene.mapping.y
    );
}

#[test]
fn legend_goes_to_the_emptiest_corner() {
    let points_of = |plot: &Plot| -> Vec<(f64, f64)> {
        let m = layout(plot).mapping;
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().map(move |&p| m.to_px(p)))
            .collect()
    };
    let inside =
        |r: &Rect, p: &(f64, f64)| p.0 >= r.x0 && p.0 <= r.x1 && p.1 >= r.y0 && p.1 <= r.y1;
    let corner = |plot: &Plot| {
        let scene = layout(plot);
        let (r, f) = (scene.legend.unwrap(), scene.mapping.frame);
        let right = r.x1 - f.x0 > f.x1 - r.x0;
        let top = r.y1 - f.y0 < f.y1 - r.y0;
        (top, right, r)
    };
    // Decreasing data leave the top-right corner empty.
    let plot = log_log();
    let (top, right, r) = corner(&plot);
    assert!(top && right, "{r:?}");
    assert!(points_of(&plot).iter().all(|p| !inside(&r, p)));
    // Increasing data fill the top-right corner.
    let mut up = Plot::new("", "", "", Scale::Linear, Scale::Linear);
    let pts: Vec<(f64, f64)> = (0..40).map(|i| (i as f64, (i * i) as f64)).collect();
    up.series
        .push(Series::new("quadratic", pts, Style::LineMarkers));
    let (top, right, r) = corner(&up);
    assert!(!(top && right), "{r:?}");
    assert!(points_of(&up).iter().all(|p| !inside(&r, p)), "{r:?}");
    // No names, no legend.
    let mut anon = up.clone();
    anon.series[0].name.clear();
    assert!(layout(&anon).legend.is_none());
    assert!(!anon.to_svg().contains("fill-opacity"));
}

#[test]
fn degenerate_inputs_give_valid_plots() {
    let base = |x, y| Plot::new("degenerate", "x", "y", x, y);
    let mut cases = Vec::new();
    cases.push(base(Scale::Linear, Scale::Linear));
    cases.push(base(Scale::Log10, Scale::Log10));
    for scale in [Scale::Linear, Scale::Log10] {
        for pts in [
            vec![],
            vec![(f64::NAN, f64::NAN), (f64::INFINITY, 1.0)],
            vec![(-1.0, 0.0), (0.0, -2.0)],
            vec![(3.0, 7.0)],
            vec![(2.0, 2.0); 5],
            vec![(1.0, 1.0), (f64::NAN, 2.0), (3.0, 3.0)],
            vec![(1e-300, 1e300), (1e300, 1e-300)],
            vec![(-f64::MAX, f64::MAX), (f64::MAX, f64::MIN_POSITIVE)],
        ] {
            for style in [Style::LineMarkers, Style::Line, Style::Guide] {
                let mut p = base(scale, scale);
                p.series.push(Series::new("s", pts.clone(), style));
                cases.push(p);
            }
        }
    }
    let mut tiny = log_log();
    (tiny.width, tiny.height) = (60, 40);
    cases.push(tiny);
    let mut empty = log_log();
    (empty.width, empty.height) = (0, 0);
    cases.push(empty);
    let mut long = log_log();
    long.title = "a very long title ".repeat(10);
    long.series[2].name = "a very long series name ".repeat(5);
    cases.push(long);
    for plot in &cases {
        let svg = plot.to_svg();
        assert!(svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"));
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "{plot:?}\n{svg}"
        );
        let (w, h, px) = plot.to_rgb8().unwrap();
        assert_eq!(
            (w, h, px.len()),
            (
                plot.width as usize,
                plot.height as usize,
                (plot.width * plot.height) as usize
            )
        );
        if plot.width >= 400 {
            // Axes with at least two labelled ticks each.
            let scene = layout(plot);
            let texts = scene
                .shapes
                .iter()
                .filter(|s| matches!(s, Shape::Text(_)))
                .count();
            assert!(texts >= 4 + 3, "{plot:?}: {texts} labels");
            assert!(
                px.iter().filter(|p| near(**p, [0, 0, 0], 2)).count() > 1000,
                "{plot:?}: no frame drawn"
            );
            // Every label lies on the canvas.
            for l in labels(&scene) {
                let half = text_width(&l.text, l.size) / 2.0;
                let (along, across) = if l.vertical { (l.y, l.x) } else { (l.x, l.y) };
                let extent = if l.vertical { plot.height } else { plot.width } as f64;
                let (lo, hi) = match l.anchor {
                    super::layout::Anchor::Start => (along, along + 2.0 * half),
                    super::layout::Anchor::Middle => (along - half, along + half),
                    super::layout::Anchor::End => (along - 2.0 * half, along),
                };
                assert!(lo >= -0.5 && hi <= extent + 0.5 && across > 0.0, "{:?} off the canvas: {lo}..{hi} of {extent}", l.text);
            }
        }
    }
}

#[test]
fn write_png_and_write_svg_produce_files() {
    let dir = tempfile::tempdir().unwrap();
    let plot = log_log();
    let png = dir.path().join("plot.png");
    let svg = dir.path().join("plot.svg");
    plot.write_png(&png).unwrap();
    plot.write_svg(&svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 800);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 560);
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), plot.to_svg());

    let mut empty = plot.clone();
    empty.width = 0;
    let bad = dir.path().join("empty.png");
    assert!(matches!(
        empty.write_png(&bad),
        Err(crate::Error::InvalidArgument(_))
    ));
    assert!(!bad.exists());
    let err = plot
        .write_svg(&dir.path().join("no/such/dir/p.svg"))
        .unwrap_err();
    assert!(
        matches!(err, crate::Error::Io { .. }) && err.to_string().contains("p.svg"),
        "{err}"
    );
}

/// Renders the example plot to /tmp/plot_example.{png,svg} and prints the render time:
/// `cargo test -p envquad --lib --release plot::tests::example -- --ignored --nocapture`.
#[test]
#[ignore]
fn example_plot_to_tmp() {
    let plot = log_log();
    let t = std::time::Instant::now();
    let n = 20;
    for _ in 0..n {
        std::hint::black_box(plot.to_rgb8().unwrap());
    }
    println!(
        "to_rgb8 800x560: {:.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    plot.write_png(Path::new("/tmp/plot_example.png")).unwrap();
    plot.write_svg(Path::new("/tmp/plot_example.svg")).unwrap();
    let mut lin = Plot::new(
        "Decentration over iterations",
        "iteration",
        "decentration (deg)",
        Scale::Linear,
        Scale::Linear,
    );
    lin.series.push(Series::new(
        "N = 64",
        (0..30)
            .map(|i| (i as f64, 4.0 * (-0.2 * i as f64).exp() + 0.1))
            .collect(),
        Style::Line,
    ));
    lin.series.push(Series::new(
        "N = 256",
        (0..30)
            .map(|i| (i as f64, 2.0 * (-0.15 * i as f64).exp() + 0.05))
            .collect(),
        Style::LineMarkers,
    ));
    lin.write_png(Path::new("/tmp/plot_example_linear.png"))
        .unwrap();
}

#[test]
fn long_titles_shrink_then_end_in_an_ellipsis_inside_the_canvas() {
    let mut last_size = f64::INFINITY;
    for len in [20usize, 60, 75, 90, 200] {
        let title: String = "t".repeat(len);
        let plot = Plot::new(title.clone(), "x", "y", Scale::Linear, Scale::Linear);
        let scene = layout(&plot);
        let t = labels(&scene)[..].iter().find(|l| l.text.starts_with("ttt")).map(|l| (*l).clone()).expect("the title is drawn");
        let half = text_width(&t.text, t.size) / 2.0;
        assert!(t.x - half >= 0.0 && t.x + half <= plot.width as f64, "{len} characters at {} px", t.size);
        assert!(t.size <= last_size && t.size >= 0.75 * 17.0 - 1e-9, "{len}: {} px", t.size);
        last_size = t.size;
        // Short titles keep their text and full size; only what cannot fit is cut.
        if len == 20 {
            assert_eq!((t.text.as_str(), t.size), (title.as_str(), 17.0));
        }
        if len == 200 {
            assert!(t.text.ends_with('…') && t.text.len() < title.len(), "{}", t.text);
        }
    }
}

#[test]
fn labels_carry_the_intended_unicode_text() {
    let mut plot = Plot::new("venice: largest weight", "N (lights)", "max |B_i| (luminance × sr)", Scale::Log10, Scale::Log10);
    plot.series.push(Series::new("‖B_i‖ ≤ σ", vec![(16.0, 0.5), (256.0, 0.05)], Style::LineMarkers));
    plot.series.push(Series::new("O(1/√N)", vec![(16.0, 0.5), (256.0, 0.125)], Style::Guide));
    let svg = plot.to_svg();
    for text in ["max |B_i| (luminance × sr)", "‖B_i‖ ≤ σ", "O(1/√N)", "venice: largest weight"] {
        assert!(svg.contains(&format!(">{text}</text>")), "{text} missing from\n{svg}");
    }
    // The rotated y label is the same string in the layout the PNG is drawn from.
    let scene = layout(&plot);
    assert!(labels(&scene).iter().any(|l| l.vertical && l.text == "max |B_i| (luminance × sr)"));
    // Proportional widths: "|" is narrower than "B", unlike a fixed-width bitmap font.
    assert!(text_width("|", 14.0) < 0.5 * text_width("B", 14.0));
}

#[test]
fn legends_never_cover_data_and_go_outside_when_the_frame_is_full() {
    // Every line, guide and marker sampled every pixel: none may lie under the legend box.
    let covered = |plot: &Plot| {
        let scene = layout(plot);
        let r = scene.legend.expect("a legend");
        let m = scene.mapping;
        let mut hits = 0;
        for s in &plot.series {
            for w in s.points.windows(2) {
                let (a, b) = (m.to_px(w[0]), m.to_px(w[1]));
                let n = (a.0 - b.0).hypot(a.1 - b.1).ceil() as usize + 1;
                hits += (0..=n).filter(|&k| {
                    let t = k as f64 / n as f64;
                    r.contains((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), 1.0)
                }).count();
            }
        }
        (hits, r, scene.mapping.frame)
    };
    // The compare plots' shape: decreasing curves and two guides fanning out from the first point.
    let (hits, r, f) = covered(&log_log());
    assert_eq!(hits, 0, "{r:?}");
    assert!(r.x1 <= f.x1 && r.y1 <= f.y1, "inside the frame: {r:?} {f:?}");
    // Data across the whole frame (a zigzag through every corner and edge middle): outside.
    let mut full = Plot::new("full", "x", "y", Scale::Linear, Scale::Linear);
    let zig: Vec<(f64, f64)> = (0..=40).map(|i| (i as f64, if i % 2 == 0 { 0.0 } else { 1.0 })).collect();
    full.series.push(Series::new("zigzag", zig, Style::Line));
    full.series.push(Series::new("flat", vec![(0.0, 0.5), (40.0, 0.5)], Style::Guide));
    let (hits, r, f) = covered(&full);
    assert_eq!(hits, 0, "{r:?}");
    assert!(r.x0 > f.x1 && r.x1 <= full.width as f64, "outside, right of the frame: {r:?} {f:?}");
    // Too narrow to go outside: the least covered place inside.
    full.width = 300;
    let scene = layout(&full);
    let r = scene.legend.unwrap();
    assert!(r.x1 <= scene.mapping.frame.x1, "{r:?}");
}
