//! Small text helpers shared by the exporters: numbers that read back bit for bit, and
//! escaping for each syntax.

/// `x` in the shortest form that parses back to the same `f64` (Rust's `{:?}`: `1.0`,
/// `0.25`, `1e-7`), valid in JSON, XML attributes, Python, pbrt and USD. Non-finite values
/// never reach the exporters (rule files are validated on read, and [`super::select_lights`]
/// and [`super::export`] refuse them in memory); `-0.0` is written as `0.0`.
pub fn num(x: f64) -> String {
    debug_assert!(x.is_finite(), "non-finite value {x} in an export");
    if x == 0.0 {
        return "0.0".into();
    }
    format!("{x:?}")
}

/// `[a, b, c]` with [`num`] for each.
pub fn list3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// A JSON string literal (quotes included); every non-ASCII character is written as
/// `\uXXXX`, so the result is plain ASCII.
pub fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || (c as u32) > 0x7e => {
                let mut buf = [0u16; 2];
                for unit in c.encode_utf16(&mut buf) {
                    out.push_str(&format!("\\u{unit:04x}"));
                }
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `s` made safe inside a one-line comment of any of the formats (`#`, `//`, `<!-- -->`):
/// no line breaks, no `--` (XML comments), printable ASCII only.
pub fn comment(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| if (' '..='~').contains(&c) { c } else if c == '\n' || c == '\r' || c == '\t' { ' ' } else { '?' })
        .collect();
    while out.contains("--") {
        out = out.replace("--", "- -");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for x in [1.0, 0.1, 1e-7, 123456.789, -2.5, 1.0 / 3.0, 6.514575e4] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(num(-0.0), "0.0");
        assert_eq!(num(2.0), "2.0");
    }

    #[test]
    fn escaping() {
        assert_eq!(json_string("a\"b\\c\u{e9}\u{1F600}"), "\"a\\\"b\\\\c\\u00e9\\ud83d\\ude00\"");
        let parsed: String = serde_json::from_str(&json_string("a\"b\\c\u{e9}\u{1F600}\n")).unwrap();
        assert_eq!(parsed, "a\"b\\c\u{e9}\u{1F600}\n");
        assert_eq!(comment("x--y\n\u{e9}---"), "x- -y ?- - -");
        assert!(!comment("a---b").contains("--"));
    }
}
