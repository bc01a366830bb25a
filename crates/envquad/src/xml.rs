//! Text for XML attribute values and character data, shared by every writer of XML
//! (`plot`'s SVG, `export`'s Mitsuba scenes).

/// `text` with XML's five special characters escaped, tab and line breaks turned into
/// spaces (an attribute value normalises them to spaces anyway), and the characters XML 1.0
/// cannot hold (other C0 controls, U+FFFE, U+FFFF) replaced by `?`.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(' '),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn escapes_markup_and_characters_xml_cannot_hold() {
        assert_eq!(escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
        assert_eq!(escape("<a & 'b'>"), "&lt;a &amp; &apos;b&apos;&gt;");
        assert_eq!(escape("x\u{1}y\u{FFFF}"), "x?y?");
        assert_eq!(escape("a\tb\nc"), "a b c");
        assert_eq!(escape("O(1/√N)"), "O(1/√N)");
    }
}
