//! The command line itself: parse errors as one line, `--threads` wherever a subcommand
//! works in parallel, options that do not apply to the chosen method refused, ranges of
//! numeric options.

mod common;

use common::*;

const ASSET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");

/// Every parse error is one line, `envquad: <problem> (see 'envquad <subcommand> --help')`,
/// status 2, with clap's suggestions folded in; --help and --version are unchanged.
#[test]
fn parse_errors_are_one_line_naming_the_argument() {
    let cases: [(&[&str], &[&str]); 9] = [
        (&["build", "--projection", "bogus", "x.hdr"], &["invalid value 'bogus' for '--projection <PROJECTION>'", "unknown projection"]),
        (&["build", "-n", "abc", "x.hdr"], &["invalid value 'abc' for '--lights <N>'"]),
        // A negative number is a bad value of -n, not an unknown flag "-1".
        (&["build", "-n", "-1", "x.hdr"], &["invalid value '-1' for '--lights <N>'"]),
        (&["export", "--to", "bogus", "r.json"], &["invalid value 'bogus' for '--to <TARGET>'", "mitsuba"]),
        (&["build", "--method", "lloid", "-o", "r.json"], &["possible values: incremental, lloyd", "a similar value exists: 'lloyd'"]),
        (&["build", "--threds", "2", "-o", "r.json"], &["unexpected argument '--threds'", "a similar argument exists: '--threads'"]),
        (&["build"], &["the following required arguments were not provided: --output <OUTPUT>"]),
        (&["info", "--json", "--json"], &["'--json' cannot be used multiple times"]),
        (&["bogus"], &["unrecognized subcommand 'bogus'", "(see 'envquad --help')"]),
    ];
    for (args, what) in cases {
        let o = envquad(args);
        assert_one_line_error(&o, 2, what);
        let e = stderr(&o);
        assert!(!e.contains("error:") && !e.contains("Usage:") && !e.contains("For more information"), "{args:?}: {e}");
        if args[0] != "bogus" {
            assert!(e.trim_end().ends_with(&format!("(see 'envquad {} --help')", args[0])), "{args:?}: {e}");
        }
    }
    let o = envquad(&["build", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("Usage: envquad build [OPTIONS] --output <OUTPUT> [MAP]..."), "{}", stdout(&o));
    let o = envquad(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stdout(&o).trim(), format!("envquad {}", env!("CARGO_PKG_VERSION")));
}

/// The help of an option that takes a projection lists every projection name, as its error
/// for a bad value does: `convert --to` and the `--projection` of every map reader.
#[test]
fn help_lists_the_projections() {
    for (sub, flag) in [("convert", "--to <TO>"), ("build", "--projection <PROJECTION>"), ("embed", "--projection <PROJECTION>")] {
        let help = ok(&envquad(&[sub, "--help"]));
        let at = help.find(flag).unwrap_or_else(|| panic!("{sub} --help: no {flag}: {help}"));
        // The option's block: up to the next option (a line indented as the options are).
        let is_option = |l: &&str| l.trim_start().starts_with('-') && l.len() - l.trim_start().len() <= 6;
        let lines: Vec<&str> = help[at..].lines().collect();
        let end = lines.iter().skip(1).position(is_option).map_or(lines.len(), |i| i + 1);
        let block = lines[..end].join("\n");
        for p in envquad::envmap::Projection::ALL {
            assert!(block.contains(p.name()), "{sub} --help: {flag} does not list {}: {block}", p.name());
        }
    }
}

/// show, convert, info and embed take `--threads` as build does: 0 is refused with build's
/// message before any work, 1 gives the same output as all cores.
#[test]
fn threads_is_taken_wherever_work_runs_in_parallel() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    ok(&envquad(&["build", ASSET, "-n", "8", "-q", "-o", s(&rule)]));
    let png = |name: &str| dir.path().join(name);
    let (p0, p1, pd) = (png("0.png"), png("1.png"), png("d.png"));
    let (c0, c1, cd) = (png("0.pfm"), png("1.pfm"), png("d.pfm"));
    let (e0, e1, ed) = (png("0.exr"), png("1.exr"), png("d.exr"));
    let commands: [(Vec<&str>, Vec<&str>); 4] = [
        (vec!["show", ASSET, s(&rule), "--width", "64", "--cells", "-o"], vec![s(&p0), s(&p1), s(&pd)]),
        (vec!["convert", ASSET, "--to", "cube", "--width", "48"], vec![s(&c0), s(&c1), s(&cd)]),
        (vec!["info", ASSET, "--json"], vec![]),
        (vec!["embed", ASSET, s(&rule), "-q", "-o"], vec![s(&e0), s(&e1), s(&ed)]),
    ];
    for (args, outs) in &commands {
        let with = |threads: Option<&str>, out: Option<&&str>| {
            let mut v = args.clone();
            v.extend(out);
            if let Some(t) = threads {
                v.extend(["--threads", t]);
            }
            envquad(&v)
        };
        let o = with(Some("0"), outs.first());
        assert_one_line_error(&o, 2, &["threads must be at least 1"]);
        if let Some(out) = outs.first() {
            assert!(!std::path::Path::new(out).exists(), "{args:?}: output after --threads 0");
        }
        let one = ok(&with(Some("1"), outs.get(1)));
        let all = ok(&with(None, outs.get(2)));
        if args[0] == "info" {
            assert_eq!(one, all);
            assert!(one.contains("\"total_rgb\""), "{one}");
        } else {
            let (a, b) = (std::fs::read(outs[1]).unwrap(), std::fs::read(outs[2]).unwrap());
            assert!(a.len() > 1000 && a == b, "{args:?}: --threads 1 changed the output");
        }
    }
}

/// `bench --threads 1` runs on one thread and says so in its header (PERFORMANCE.md's
/// instruction counts are for one thread); 0 is refused.
#[test]
fn bench_takes_threads_and_prints_it() {
    assert_one_line_error(&envquad(&["bench", "--no-large", "--threads", "0"]), 2, &["threads must be at least 1"]);
    let (mut child, first) = bench_on_one_thread(std::process::Stdio::null());
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(first, "threads: 1 (--threads)");
}

/// An option of `envquad build` that the chosen method would ignore is refused, naming it
/// and the methods it is for; at its default value (a script passing `-m 16` always) it is
/// accepted, and every option is accepted by a method that uses it.
#[test]
fn build_refuses_options_its_method_ignores() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.json");
    let refused: [(&str, &[&str], &str); 12] = [
        ("incremental", &["-m", "4"], "-m 4: incremental does not use it (it is for --method interleaved and balanced-interleaved)"),
        ("lloyd", &["--rules", "4"], "-m 4: lloyd does not use it"),
        ("median-cut", &["--rounds", "2"], "--rounds 2: median-cut does not use it (it is for --method interleaved)"),
        ("incremental", &["--alpha", "0.05"], "--alpha 0.05: incremental does not use it"),
        ("lloyd", &["--steering", "exact"], "--steering exact: lloyd does not use it (it is for --method incremental and interleaved)"),
        ("lloyd", &["--schedule", "scaled"], "--schedule scaled: lloyd does not use it"),
        ("variance-min", &["--steering", "coarse"], "--steering coarse: variance-min does not use it"),
        ("median-cut", &["--threshold-deg", "2"], "--threshold-deg 2: median-cut does not use it (it is for --method lloyd, incremental, interleaved and the balanced methods)"),
        ("variance-min", &["--seed", "3"], "--seed 3: variance-min does not use it"),
        ("median-cut", &["--max-iterations", "10"], "--max-iterations 10: median-cut does not use it"),
        ("median-cut", &["--history", "h.csv"], "--history: median-cut has no relaxation history"),
        ("interleaved", &["--alpha", "100"], "--alpha 100: the perturbation cone's half-angle is in radians and must be in (0, π/2]"),
    ];
    for (method, extra, msg) in refused {
        let o = envquad(&[&["build", ASSET, "-n", "4", "--method", method, "-o", s(&out)][..], extra].concat());
        assert_one_line_error(&o, 2, &[msg]);
        assert!(!out.exists(), "{method} {extra:?}");
    }
    for alpha in ["0", "-0.1", "1.5708", "NaN"] {
        let o = envquad(&["build", ASSET, "-n", "4", "--method", "interleaved", "-m", "2", &format!("--alpha={alpha}"), "-o", s(&out)]);
        assert_one_line_error(&o, 2, &[&format!("--alpha {alpha}"), "(0, π/2]"]);
    }
    let accepted: [(&str, &[&str]); 5] = [
        ("median-cut", &["-m", "16", "--seed", "1", "--rounds", "4", "--steering", "auto"]),
        ("lloyd", &["--seed", "3", "--max-iterations", "50", "--threshold-deg", "3"]),
        ("incremental", &["--steering", "exact", "--schedule", "scaled", "--seed", "2"]),
        ("interleaved", &["-m", "2", "--rounds", "1", "--alpha", "0.2", "--steering", "coarse"]),
        ("interleaved", &["-m", "2", "--rounds", "1", "--alpha", "1.5707963267948966"]),
    ];
    for (method, extra) in accepted {
        ok(&envquad(&[&["build", ASSET, "-n", "4", "--method", method, "-q", "-o", s(&out)][..], extra].concat()));
        let set = envquad::rule::read_rule_file(&out).unwrap();
        assert_eq!(set.method["name"], method);
        assert_eq!(set.rules.len(), if method == "interleaved" { 2 } else { 1 });
    }
    assert_eq!(envquad::rule::read_rule_file(&out).unwrap().method["alpha_rad"], std::f64::consts::FRAC_PI_2);
}

/// `eval --normals` above 10⁶ (minutes of work) is refused before the map is read, as is 0;
/// `compare` takes the same bound.
#[test]
fn eval_caps_the_number_of_normals() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    ok(&envquad(&["build", ASSET, "-n", "4", "-q", "-o", s(&rule)]));
    let o = envquad(&["eval", ASSET, s(&rule), "--normals", "100000000"]);
    assert_one_line_error(&o, 2, &["--normals 100000000: at most 1000000 normals"]);
    assert_one_line_error(&envquad(&["eval", ASSET, s(&rule), "--normals", "0"]), 2, &["--normals: the irradiance error needs at least one normal"]);
    let o = envquad(&["compare", ASSET, "-n", "4", "--normals", "1000001", "--out", s(&dir.path().join("cmp"))]);
    assert_one_line_error(&o, 2, &["--normals 1000001: at most 1000000 normals"]);
    let v: serde_json::Value = serde_json::from_str(&ok(&envquad(&["eval", ASSET, s(&rule), "--normals", "64", "--json"]))).unwrap();
    assert_eq!(v["normals"], 64);
}

/// `eval`'s time says what it measures: the evaluation's own time ("(12.85 s)" left out the
/// reading of the map and a peer's resampling, 23.6 s for a 71 s run), the map's reading and
/// the whole command; the JSON has the same three.
#[test]
fn eval_times_are_labelled() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    ok(&envquad(&["build", ASSET, "-n", "4", "-q", "-o", s(&rule)]));
    let out = ok(&envquad(&["eval", ASSET, s(&rule), "--normals", "64"]));
    let last = out.trim_end().lines().last().unwrap();
    // "(evaluation E s; map read in R s; T s in all)"
    let body = last.strip_prefix("(evaluation ").and_then(|l| l.strip_suffix(" s in all)")).unwrap_or_else(|| panic!("{last}"));
    let (eval, rest) = body.split_once(" s; map read in ").unwrap_or_else(|| panic!("{last}"));
    let (read, all) = rest.split_once(" s; ").unwrap_or_else(|| panic!("{last}"));
    let numbers: Vec<f64> = [eval, read, all].iter().map(|t| t.parse().unwrap_or_else(|_| panic!("{last}"))).collect();
    assert!(numbers[0] <= numbers[2] && numbers[1] <= numbers[2], "{last}");
    let v: serde_json::Value = serde_json::from_str(&ok(&envquad(&["eval", ASSET, s(&rule), "--normals", "64", "--json"]))).unwrap();
    let t = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("no {k}: {v}"));
    assert!(t("seconds") <= t("total_seconds") && t("map_read_seconds") <= t("total_seconds") && t("map_read_seconds") > 0.0, "{v}");
}

/// A file name with a newline (or another control character) is quoted escaped, so the
/// error stays one line.
#[test]
fn control_characters_in_file_names_are_escaped() {
    let o = envquad(&["info", "no\nsuch\tmap.hdr"]);
    assert_one_line_error(&o, 5, &["no\\nsuch\\tmap.hdr"]);
    // Ordinary names are printed as they are.
    assert_one_line_error(&envquad(&["info", "no such map.hdr"]), 5, &["no such map.hdr: "]);
    // The values a parse error quotes are escaped too.
    assert_one_line_error(&envquad(&["build", "-n", "1\n2", "-o", "r.json"]), 2, &["invalid value '1\\n2' for '--lights <N>'", "is not a whole number"]);
    assert_one_line_error(&envquad(&["build", "--method", "a\nb", "-o", "r.json"]), 2, &["invalid value 'a\\nb' for '--method <METHOD>'", "possible values: incremental"]);
}

/// `envquad bench | head -1`: once the reader is gone, the next line ends the process the way
/// SIGPIPE ends any command-line tool — no panic about a broken pipe.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let (child, first) = bench_on_one_thread(std::process::Stdio::piped());
    assert!(first.starts_with("threads:"), "{first}");
    // The reader has been dropped: the pipe is closed.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "status {:?}", out.status);
}

/// `envquad bench --no-large --repeat 1 --threads 1` on the embedded map, started with its
/// stdout piped and read up to the first line, which is returned; its stdout pipe is closed.
fn bench_on_one_thread(stderr: std::process::Stdio) -> (std::process::Child, String) {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_envquad"))
        .args(["bench", "--no-large", "--repeat", "1", "--threads", "1"])
        .stdout(std::process::Stdio::piped())
        .stderr(stderr)
        .spawn()
        .unwrap();
    let first = std::io::BufReader::new(child.stdout.take().unwrap()).lines().next().unwrap().unwrap();
    (child, first)
}

/// `bench` draws no progress bar when stderr is not a terminal: the first table row reaches
/// stdout while stderr stays empty; `-q` is accepted.
#[test]
fn bench_is_quiet_when_not_on_a_terminal() {
    use std::io::{BufRead, Read};
    assert_one_line_error(&envquad(&["bench", "-q", "--no-large", "--threads", "0"]), 2, &["threads must be at least 1"]);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_envquad"))
        .args(["bench", "--no-large", "--repeat", "1", "--threads", "1"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let first_row = lines.find_map(|l| l.ok().filter(|l| l.contains("incremental N=256 |"))).expect("a table row");
    child.kill().unwrap();
    child.wait().unwrap();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(first_row.starts_with("| embedded:rooitou_park_1k.hdr |"), "{first_row}");
    assert!(err.is_empty(), "stderr is not a terminal, yet: {err:?}");
}

/// On a terminal (a pseudo-terminal made by util-linux `script`), `bench` draws its progress
/// bar: "N/M cases" and the case being timed.
#[cfg(unix)]
#[test]
fn bench_shows_progress_on_a_terminal() {
    use std::io::Read;
    if std::process::Command::new("script").arg("--version").output().is_err() {
        eprintln!("SKIPPED bench_shows_progress_on_a_terminal: util-linux `script` not found (no pseudo-terminal to run bench on)");
        return;
    }
    let cmd = format!("{} bench --no-large --repeat 1 --threads 1", env!("CARGO_BIN_EXE_envquad"));
    let mut child = std::process::Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let (mut seen, mut buf) = (String::new(), [0u8; 4096]);
    // Until the bar shows a finished case (or the output ends).
    while !(seen.contains("cases") && seen.contains("1/10")) {
        match out.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(k) => seen.push_str(&String::from_utf8_lossy(&buf[..k])),
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(seen.contains("bench [") && seen.contains("1/10 cases") && seen.contains("incremental N=256"), "no progress bar in {seen:?}");
}
