//! XML text for the SVG writer: escaping, and [`SvgText`], a buffer whose `write!` and
//! `writeln!` cannot fail (so no drawing function returns a `fmt::Result` nobody can act on).

use std::fmt;

/// Escapes `&`, `<`, `>`, `"` and `'` for use in XML text and attribute values.
pub fn escape_xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters other than tab and newline are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// SVG text being written. `write!(text, …)` and `writeln!(text, …)` append to it and
/// return nothing: appending to a `String` cannot fail.
#[derive(Clone, Debug, Default)]
pub(super) struct SvgText(String);

impl SvgText {
    /// Appends formatted text; the target of `write!` and `writeln!`. Infallible: it goes
    /// through [`fmt::format`], as `format!` does, rather than through `fmt::Write`, whose
    /// `Result` a `String` never sets.
    pub(super) fn write_fmt(&mut self, args: fmt::Arguments<'_>) {
        match args.as_str() {
            Some(s) => self.0.push_str(s),
            None => self.0.push_str(&fmt::format(args)),
        }
    }

    /// Appends text as it is.
    pub(super) fn push_str(&mut self, s: &str) {
        self.0.push_str(s);
    }

    /// The text written so far.
    pub(super) fn as_str(&self) -> &str {
        &self.0
    }

    /// Whether nothing has been written.
    pub(super) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The finished text.
    pub(super) fn into_string(self) -> String {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping() {
        assert_eq!(
            escape_xml(r#"a<b & "c"'"#),
            "a&lt;b &amp; &quot;c&quot;&apos;"
        );
    }

    #[test]
    fn writing_appends() {
        let mut t = SvgText::default();
        assert!(t.is_empty());
        write!(t, "a{}", 1);
        writeln!(t, "<b/>");
        t.push_str("c");
        assert_eq!(t.as_str(), "a1<b/>\nc");
        assert_eq!(t.into_string(), "a1<b/>\nc");
    }
}
