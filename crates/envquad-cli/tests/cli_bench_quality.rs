//! `envquad bench --quality` on a tiny grid: the CSV's columns and rows, and on a constant map
//! the unbiased estimators (rqmc with env sampling, quad-stratified) have a mean bias within
//! noise of the reference.

mod common;
use common::*;

#[test]
fn quality_csv_has_every_method_and_unbiased_estimators_show_no_bias() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("constant.pfm");
    envquad::io::write_pfm(&map, &envquad::image::RgbImage::from_data(64, 32, vec![[1.5, 1.0, 0.5]; 64 * 32])).unwrap();
    let out = dir.path().join("q");
    let text = ok(&envquad(&["bench", "--quality", s(&map), "--out", s(&out), "--lights", "2,8", "--size", "40x30", "--spp", "4", "--reference-rays", "64", "--threads", "2"]));
    assert!(text.contains("| map | method | K=2 | K=8 |"), "{text}");
    let csv = std::fs::read_to_string(out.join("quality.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in ["map", "mesh", "k", "method", "estimator", "rmse", "relative_rmse", "mean_bias_rel", "mean_bias_se_rel", "reference_rmse", "clear_of_reference", "build_s", "render_s", "efficiency", "irradiance_rms_rel"] {
        assert!(header.contains(&col), "column {col} missing: {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let methods: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col("method")]).filter(|m| *m != "rqmc").collect();
    for m in ["incremental", "lloyd", "interleaved", "median-cut", "variance-min"] {
        assert!(methods.contains(m), "{m} missing: {methods:?}");
    }
    // Per K: rqmc, and each method's rule by quad and by quad-stratified.
    assert_eq!(rows.len(), 2 * (1 + 2 * methods.len()), "{csv}");
    let f = |r: &[&str], c: &str| r[col(c)].parse::<f64>().unwrap_or_else(|_| panic!("{c}: {:?}", r[col(c)]));
    for r in &rows {
        assert_eq!(r.len(), header.len());
        let (rmse, reference) = (f(r, "rmse"), f(r, "reference_rmse"));
        assert!(rmse.is_finite() && rmse >= 0.0 && reference > 0.0, "{r:?}");
        let k = f(r, "k") as usize;
        assert_eq!(f(r, "shadow_rays_per_eye_ray") as usize, k, "equal shadow rays: {r:?}");
        if matches!(r[col("estimator")], "rqmc-env" | "quad-stratified") {
            let (bias, se) = (f(r, "mean_bias_rel"), f(r, "mean_bias_se_rel"));
            assert!(bias.abs() < 5.0 * se + 2e-3, "unbiased estimator with bias {bias} ± {se}: {r:?}");
        }
    }
    assert!(out.join("summary.md").is_file());
    assert!(std::fs::read_dir(out.join("plots")).unwrap().any(|e| e.unwrap().path().extension().is_some_and(|x| x == "png")));
}

#[test]
fn quality_refuses_bad_arguments_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let o = envquad(&["bench", "--quality"]);
    assert_one_line_error(&o, 2, &["--out"]);
    let o = envquad(&["bench", "--quality", "--out", s(dir.path()), "--size", "40"]);
    assert_one_line_error(&o, 2, &["--size", "WxH"]);
    let o = envquad(&["bench", "--quality", "--out", s(dir.path()), "--lights", "0,4"]);
    assert_one_line_error(&o, 2, &["--lights"]);
}
