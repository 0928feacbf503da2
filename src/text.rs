//! [`Text`]: a text buffer whose `write!` and `writeln!` cannot fail, for the reports, the
//! CSV and the SVG figures (so that no writer returns a `fmt::Result` nobody can act on, and
//! none is dropped with `let _ =`).

use std::fmt;

/// Text being written. `write!(text, …)` and `writeln!(text, …)` append to it and return
/// nothing: appending to a `String` cannot fail.
#[derive(Clone, Debug, Default)]
pub struct Text(String);

impl Text {
    /// An empty buffer with room for `bytes`.
    pub fn with_capacity(bytes: usize) -> Self {
        Self(String::with_capacity(bytes))
    }

    /// Appends formatted text; the target of `write!` and `writeln!`. `String`'s
    /// `fmt::Write` never fails; only a `Display` implementation that returns an error
    /// could, which is a bug (`format!` panics on it too).
    pub fn write_fmt(&mut self, args: fmt::Arguments<'_>) {
        fmt::Write::write_fmt(&mut self.0, args)
            .expect("a Display implementation returned an error");
    }

    /// Appends text as it is.
    pub fn push_str(&mut self, s: &str) {
        self.0.push_str(s);
    }

    /// Appends one character.
    pub fn push(&mut self, c: char) {
        self.0.push(c);
    }

    /// The text written so far.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Whether nothing has been written.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The finished text.
    pub fn into_string(self) -> String {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writing_appends() {
        let mut t = Text::default();
        assert!(t.is_empty());
        write!(t, "a{}", 1);
        writeln!(t, "<b/>");
        t.push_str("c");
        t.push('d');
        assert_eq!(t.as_str(), "a1<b/>\ncd");
        assert_eq!(t.into_string(), "a1<b/>\ncd");
    }
}
