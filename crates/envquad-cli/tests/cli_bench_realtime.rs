//! `envquad bench --quality --realtime` on a tiny grid: the CSV's columns, every light set at
//! every K (the K = 1 baselines once), and on a constant map (nothing above EEVEE's threshold)
//! the EEVEE-style set has no light, so its image is all unshadowed ambient and brighter than
//! the shadowed reference.

mod common;
use common::*;

#[test]
fn realtime_csv_has_every_light_set() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("constant.pfm");
    envquad::io::write_pfm(&map, &envquad::image::RgbImage::from_data(64, 32, vec![[1.5, 1.0, 0.5]; 64 * 32])).unwrap();
    let out = dir.path().join("rt");
    let text = ok(&envquad(&["bench", "--quality", "--realtime", s(&map), "--out", s(&out), "--lights", "1,4", "--size", "24x18", "--spp", "1", "--reference-rays", "32", "--threads", "2"]));
    assert!(text.contains("| map | K |") && text.contains("lower relative RMSE than every baseline"), "{text}");
    let csv = std::fs::read_to_string(out.join("realtime.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in ["map", "mesh", "k", "method", "lights", "lights_luminance_fraction", "build_s", "rmse", "relative_rmse", "mean_bias_rel", "mean_bias_se_rel", "reference_relative_rmse"] {
        assert!(header.contains(&col), "column {col} missing: {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let at = |k: &str, m: &str| rows.iter().filter(|r| r[col("k")] == k && r[col("method")] == m).count();
    for k in ["1", "4"] {
        for m in ["budget (default F)", "budget F=1", "budget F=2", "budget F=4", "budget F=8", "budget-mc F=4", "median-cut+SH"] {
            assert_eq!(at(k, m), 1, "K = {k}, {m}: {csv}");
        }
    }
    assert_eq!((at("1", "eevee-sun"), at("1", "filament-sh"), at("4", "eevee-sun")), (1, 1, 0));
    for r in &rows {
        assert_eq!(r.len(), header.len());
        let lights: usize = r[col("lights")].parse().unwrap();
        assert!(lights <= r[col("k")].parse().unwrap(), "{r:?}");
        assert!(r[col("rmse")].parse::<f64>().unwrap().is_finite(), "{r:?}");
    }
    let eevee = rows.iter().find(|r| r[col("method")] == "eevee-sun").unwrap();
    assert_eq!(eevee[col("lights")], "0", "nothing above the threshold: {eevee:?}");
    let bias: f64 = eevee[col("mean_bias_rel")].parse().unwrap();
    assert!(bias > 0.0, "ambient only, no shadow: brighter than the reference ({bias})");
}
