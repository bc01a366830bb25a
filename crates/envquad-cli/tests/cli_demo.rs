//! `envquad demo --quick`: every promised file, and the table with the four methods.

use std::process::Command;

#[test]
fn quick_demo_writes_everything_it_promises() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = Command::new(env!("CARGO_BIN_EXE_envquad")).args(["demo", "--quick", "-q", "--out", out.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains(out.to_str().unwrap()) && text.contains("figure6.png"), "{text}");
    let mut files = vec!["figure6.png", "results.md", "results.csv", "rule_single.json", "rule_single.png", "rule_interleaved.json", "rule_interleaved.png"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for m in ["rqmc", "quad", "quad-perturbed", "quad-interleaved", "quad-stratified", "reference"] {
        for ext in ["exr", "png", "json"] {
            files.push(format!("{m}.{ext}"));
        }
    }
    for f in &files {
        let p = out.join(f);
        assert!(p.is_file() && std::fs::metadata(&p).unwrap().len() > 0, "missing {f}");
    }
    let img = envquad::io::read_image(&out.join("quad-interleaved.exr"), &Default::default()).unwrap().image;
    assert_eq!((img.width, img.height), (160, 120));
    // The table: the four methods of Figure 6 with finite positive errors, and the reference.
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    for m in ["rqmc", "quad", "quad-perturbed", "quad-interleaved", "quad-stratified"] {
        let r = rows.iter().find(|r| r[0] == m).unwrap_or_else(|| panic!("no row for {m}:\n{csv}"));
        let rmse: f64 = r[col("rmse")].parse().unwrap();
        assert!(rmse > 0.0 && rmse.is_finite(), "{m}: {rmse}");
        assert_eq!(r[col("shadow_rays_per_eye_ray")], "32", "{m}");
        let per_px: f64 = r[col("shadow_rays_per_pixel")].parse().unwrap();
        assert!(per_px > 0.0 && per_px <= 4.0 * 32.0, "{m}: {per_px}");
    }
    assert!(rows.iter().any(|r| r[0] == "reference"));
    let md = std::fs::read_to_string(out.join("results.md")).unwrap();
    for m in ["rqmc", "quad-perturbed", "quad-interleaved", "quad-stratified", "Monte Carlo with environment importance sampling", "efficiency", "RMSE", "reference"] {
        assert!(md.contains(m), "results.md lacks {m}");
    }
    let fig = std::fs::read(out.join("figure6.png")).unwrap();
    assert!(fig.starts_with(b"\x89PNG"));
}
