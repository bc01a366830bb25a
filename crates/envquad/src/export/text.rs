//! Small text helpers shared by the exporters: numbers that read back bit for bit, and
//! escaping for each syntax.

/// Where an exporter writes its text: an [`std::io::Write`] (a file, or a `Vec<u8>` for
/// [`super::export`]'s string), line by line, so that no export holds its whole output. The
/// first write error is kept and every later write skipped; [`Sink::finish`] returns it.
pub struct Sink<'a> {
    w: &'a mut dyn std::io::Write,
    error: Option<std::io::Error>,
}

impl<'a> Sink<'a> {
    /// A sink writing to `w`.
    pub fn new(w: &'a mut dyn std::io::Write) -> Sink<'a> {
        Sink { w, error: None }
    }
    /// Writes `t`.
    pub fn push_str(&mut self, t: &str) {
        if self.error.is_none() {
            if let Err(e) = self.w.write_all(t.as_bytes()) {
                self.error = Some(e);
            }
        }
    }
    /// Writes `c`.
    pub fn push(&mut self, c: char) {
        self.push_str(c.encode_utf8(&mut [0u8; 4]));
    }
    /// Writes `v` as compact JSON.
    pub fn json(&mut self, v: &impl serde::Serialize) {
        if self.error.is_none() {
            if let Err(e) = serde_json::to_writer(&mut *self.w, v) {
                self.error = Some(e.into());
            }
        }
    }
    /// The first write error, if any.
    pub fn finish(self) -> std::io::Result<()> {
        self.error.map_or(Ok(()), Err)
    }
}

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

/// A Python string literal (double quotes included) holding exactly `s`, in printable ASCII:
/// `\\`, `\"`, `\n`, `\r`, `\t`, `\xHH` for the other C0 controls and DEL, `\uXXXX` /
/// `\UXXXXXXXX` for every non-ASCII character (Python Language Reference, 2.4.1 "String and
/// Bytes literals": these escapes mean the same in every Python 3). The result never
/// contains a line break, a quote it does not escape, or a backslash that starts anything
/// but one of these escapes, so it cannot end early or open a docstring.
pub fn py_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => out.push_str(&format!("\\x{:02x}", c as u32)),
            c if (c as u32) <= 0x7e => out.push(c),
            c if (c as u32) <= 0xffff => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push_str(&format!("\\U{:08x}", c as u32)),
        }
    }
    out.push('"');
    out
}

/// A USDA double-quoted string literal holding exactly `s` (UTF-8 kept as it is; a `.usda`
/// layer is UTF-8). OpenUSD's text parser (`pxr/usd/sdf/textFileFormat.lex` / PEGTL grammar,
/// `Sdf_EvalQuotedString` with `TfEscapeStringReplaceChar`, pxr/base/tf/stringUtils.cpp)
/// allows no line break inside a one-line string and knows `\\ \" \a \b \f \n \r \t \v`,
/// `\xH..` (hex of any length in older releases, so never used here) and up to three octal
/// digits: `\\` and `\"` are escaped, and every other control character (C0, DEL) is written
/// as exactly three octal digits, `\ooo`, which no following character can extend.
pub fn usd_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => out.push_str(&format!("\\{:03o}", c as u32)),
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
        assert_eq!(comment("x--y\n\u{e9}---"), "x- -y ?- - -");
        assert!(!comment("a---b").contains("--"));
        assert_eq!(py_string("a\"\"\"b\\\n\u{0}\u{e9}\u{2028}\u{1F600}'"), "\"a\\\"\\\"\\\"b\\\\\\n\\x00\\u00e9\\u2028\\U0001f600'\"");
        assert_eq!(usd_string("a\"b\\c\n\u{0}7\u{e9}"), "\"a\\\"b\\\\c\\012\\0007\u{e9}\"");
    }
}
