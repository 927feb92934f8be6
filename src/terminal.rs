//! Text on its way to a terminal. A message echoes what a user gave it (an OBJ token, a TOML
//! key, a material name, a command-line value), and that text may carry terminal escape
//! sequences (`ESC ] 0 ; title BEL` sets the window's title) or be a megabyte long. Every
//! error line and every warning vkshade prints passes through [`fn@line`], which writes control
//! characters as visible escapes and cuts over-long echoed values; [`InputError`]'s `Display`
//! does the same, so that a library caller gets the same safe line.
//!
//! [`InputError`]: crate::error::InputError

use std::borrow::Cow;

/// The most characters one echoed value keeps: a quoted span (`` `...` ``, `"..."`) or a
/// stretch without whitespace. Far above any real name, key or token; a longer one keeps its
/// first and last characters around `…`, and says its length.
pub(crate) const MAX_ECHO_CHARS: usize = 200;

/// The most characters one printed line keeps, whatever it holds (an echoed value with spaces
/// in it, not quoted).
pub(crate) const MAX_LINE_CHARS: usize = 2000;

/// `text` as one line safe for a terminal: control characters escaped (`escape_controls`),
/// each echoed value longer than `MAX_ECHO_CHARS` cut, and the whole kept within
/// `MAX_LINE_CHARS`. A line that is already safe comes back as it is: applying it twice is
/// applying it once.
pub fn line(text: &str) -> String {
    let escaped = escape_controls(text);
    let short = shorten_values(&escaped);
    let count = short.chars().count();
    if count <= MAX_LINE_CHARS {
        return short;
    }
    // Room for the note, so that the result stays within the limit (and a second pass keeps it).
    let keep = MAX_LINE_CHARS - 40;
    let head: String = short.chars().take(keep).collect();
    format!("{head}… ({count} characters)")
}

/// Prints `warning: MESSAGE` on stderr, made safe by [`fn@line`]: the one way vkshade warns.
pub fn warn(message: &str) {
    eprintln!("warning: {}", line(message));
}

/// `text` with every control character (C0, DEL, C1), the bidirectional-text controls and the
/// Unicode line and paragraph separators written as visible escapes: `\n`, `\r`, `\t`,
/// `\u{1b}`. Everything else, any script or symbol, is kept.
pub(crate) fn escape_controls(text: &str) -> Cow<'_, str> {
    if !text.chars().any(needs_escape) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if needs_escape(c) => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

/// Whether a terminal would act on `c` or it would hide or reorder the text around it.
fn needs_escape(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{2028}' | '\u{2029}')
        || ('\u{202a}'..='\u{202e}').contains(&c)
        || ('\u{2066}'..='\u{2069}').contains(&c)
}

/// `text` with each quoted span and each stretch without whitespace longer than
/// [`MAX_ECHO_CHARS`] cut to `first…last` characters and `(N characters)` after it.
fn shorten_values(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * MAX_LINE_CHARS));
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        let quoted = (c == '`' || c == '"').then(|| rest[1..].find(c)).flatten();
        if let Some(end) = quoted {
            out.push(c);
            push_cut(&mut out, &rest[1..1 + end], Some(c));
            rest = &rest[2 + end..];
        } else if c.is_whitespace() || c == '`' || c == '"' {
            out.push(c);
            rest = &rest[c.len_utf8()..];
        } else {
            let end = rest.find(|c: char| c.is_whitespace() || c == '`' || c == '"').unwrap_or(rest.len());
            // Punctuation after a word (`key:`) stays after the note on its length.
            let word = rest[..end].trim_end_matches([':', ',', ';']);
            push_cut(&mut out, word, None);
            out.push_str(&rest[word.len()..end]);
            rest = &rest[end..];
        }
    }
    out
}

/// Pushes `value` (then its closing quote), cut as [`shorten_values`] says.
fn push_cut(out: &mut String, value: &str, close: Option<char>) {
    let count = value.chars().count();
    if count <= MAX_ECHO_CHARS {
        out.push_str(value);
        out.extend(close);
        return;
    }
    // Most of it from the start (a name, a key), the end too (a path's file name).
    let tail = MAX_ECHO_CHARS / 4;
    out.extend(value.chars().take(MAX_ECHO_CHARS - 1 - tail));
    out.push('…');
    out.extend(value.chars().skip(count - tail));
    out.extend(close);
    out.push_str(&format!(" ({count} characters)"));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_unicode_kept() {
        let text = "f 1 2 \u{1b}]0;pwned\u{7}3\r\n\t\u{7f}\u{9b}2J \u{202e}txt.exe";
        assert_eq!(line(text), "f 1 2 \\u{1b}]0;pwned\\u{7}3\\r\\n\\t\\u{7f}\\u{9b}2J \\u{202e}txt.exe");
        let unicode = "matériau « 金 » — naïve ✓ λ=550 nm";
        assert_eq!(line(unicode), unicode);
        assert!(matches!(escape_controls(unicode), Cow::Borrowed(_)));
    }

    #[test]
    fn long_echoed_values_are_cut_with_their_length() {
        let name = "X".repeat(1_000_000);
        let message = format!("unknown illuminant `{name}`; known: A, D65");
        let cut = line(&message);
        let (head, tail) = ("X".repeat(149), "X".repeat(50));
        assert_eq!(cut, format!("unknown illuminant `{head}…{tail}` (1000000 characters); known: A, D65"));
        // Unquoted stretches, double quotes, and a value with spaces in it.
        let word = format!("materials.{name}.shininess: must be >= 0");
        let (head, tail) =
            (format!("materials.{}", "X".repeat(139)), format!("{}.shininess", "X".repeat(40)));
        assert_eq!(line(&word), format!("{head}…{tail} (1000020 characters): must be >= 0"));
        let spaced = "a ".repeat(100_000);
        let cut = line(&format!("\"{spaced}\""));
        assert!(cut.contains('…') && cut.ends_with("a \" (200000 characters)"), "{cut}");
        assert_eq!(cut.chars().count(), 1 + MAX_ECHO_CHARS + 1 + " (200000 characters)".len());
        let clap = line(&format!("invalid value '{spaced}' for '--eye'"));
        assert!(clap.chars().count() <= MAX_LINE_CHARS && clap.ends_with("characters)"));
        // Already safe: unchanged, and a second pass changes nothing.
        for text in [cut.as_str(), clap.as_str(), "scene.toml:3:5: image.width: at least 1"] {
            assert_eq!(line(text), text);
        }
        // An unmatched quote is just a character.
        assert_eq!(line("it's `open"), "it's `open");
    }
}
