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
    assert!(stdout(&o).contains("Usage: envquad build [OPTIONS] --output <OUTPUT> [MAP]"), "{}", stdout(&o));
    let o = envquad(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stdout(&o).trim(), format!("envquad {}", env!("CARGO_PKG_VERSION")));
}
