//! `envquad demo --quick`: every promised file, and the table with Figure 6's methods and the balanced rules.

use std::process::Command;

#[test]
fn quick_demo_writes_everything_it_promises() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = Command::new(env!("CARGO_BIN_EXE_envquad")).args(["demo", "--quick", "-q", "--out", out.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains(out.to_str().unwrap()) && text.contains("figure6.png"), "{text}");
    let mut files = vec!["figure6.png", "results.md", "results.csv", "rule_single.json", "rule_single.png", "rule_interleaved.json", "rule_interleaved.png", "rule_balanced.json", "rule_balanced_interleaved.json"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for m in ["rqmc", "quad", "quad-perturbed", "quad-interleaved", "quad-stratified", "quad-balanced", "quad-balanced-interleaved", "reference"] {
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
    for m in ["rqmc", "quad", "quad-perturbed", "quad-interleaved", "quad-stratified", "balanced", "balanced-interleaved"] {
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

/// `demo --env MAP --mesh FILE`: the user's map and mesh, named in the table; a map that cannot
/// be read is refused before the output folder is made.
#[test]
fn demo_takes_the_users_map_and_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("box.obj");
    let mut obj = String::new();
    for i in 0..8 {
        obj.push_str(&format!("v {} {} {}\n", (i & 1) as f64 - 0.5, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64 - 0.5));
    }
    for q in [[1, 2, 4, 3], [5, 7, 8, 6], [1, 5, 6, 2], [3, 4, 8, 7], [1, 3, 7, 5], [2, 6, 8, 4]] {
        obj.push_str(&format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]));
    }
    std::fs::write(&mesh, obj).unwrap();
    // A map of its own: the embedded one turned by 90° (another map to the renderer).
    let asset = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let map = dir.path().join("turned.exr");
    let conv = Command::new(env!("CARGO_BIN_EXE_envquad")).args(["convert", asset, map.to_str().unwrap(), "--rotate", "90", "--width", "256", "-q"]).output().unwrap();
    assert!(conv.status.success(), "{}", String::from_utf8_lossy(&conv.stderr));
    let out = dir.path().join("demo");
    let run = |extra: &[&str], out: &std::path::Path| {
        let mut args = vec!["demo", "--quick", "-q", "--out", out.to_str().unwrap(), "--reference-rays", "8", "--mesh", mesh.to_str().unwrap(), "--mesh-rotate", "30"];
        args.extend(extra);
        Command::new(env!("CARGO_BIN_EXE_envquad")).args(&args).output().unwrap()
    };
    let o = run(&["--env", map.to_str().unwrap()], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(md.contains(&format!("{} on a plane under {}", mesh.display(), map.display())), "{md}");
    let rule: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("rule_single.json")).unwrap()).unwrap();
    assert_eq!(rule["source"]["file"], map.display().to_string());
    assert_eq!(rule["source"]["width"], 256);
    let scene: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("quad.json")).unwrap()).unwrap();
    assert!(scene["stats"]["eye_rays"].as_u64().unwrap() > 0);
    // A missing map: one line naming it, exit status 5, no folder.
    let none = dir.path().join("none");
    let o = run(&["--env", dir.path().join("missing.hdr").to_str().unwrap()], &none);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(5), "{err}");
    assert!(err.starts_with("envquad: ") && err.contains("missing.hdr") && err.trim_end().lines().count() == 1, "{err}");
    assert!(!none.exists());
    // The map options apply to --env (here: a rotation that is not a number).
    let o = run(&["--env", map.to_str().unwrap(), "--rotate", "nan"], &none);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!none.exists());
}
