//! A scene file cut into its head (every table but the `[[objects]]`) and runs of whole
//! `[[objects]]` tables, so that [`super::parse`] hands the TOML parser a few thousand
//! objects at a time: its document tree costs about 2.7 kB an object table (a 64 MiB file of
//! a million cubes would peak near 3 GB), the [`super::schema::RawObject`] it gives about 150
//! bytes.
//!
//! The cut is made only where it cannot change what the file means: at table headers, found
//! by following strings, comments and brackets, with every line outside the `[[objects]]`
//! tables kept in the head at its own line and column. Anything this does not follow — a
//! header that names `objects` otherwise (`[objects.x]`, `[["objects"]]`), a root key
//! `objects` beside `[[objects]]` tables, an unterminated string or bracket — makes
//! [`Sections::of`] decline, and the file is parsed whole, as TOML defines it.

use std::borrow::Cow;
use std::ops::Range;

/// The most `[[objects]]` tables parsed at once: about 11 MB of document tree.
pub const OBJECTS_PER_RUN: usize = 4096;

/// A scene file's text, cut.
#[derive(Debug, Clone, PartialEq)]
pub struct Sections<'a> {
    /// The text with the lines of every `[[objects]]` table emptied (so every other line keeps
    /// its number and column).
    pub head: Cow<'a, str>,
    /// Byte ranges of the text, in order: each a run of at most [`OBJECTS_PER_RUN`] whole
    /// `[[objects]]` tables, the header of the first at its start.
    pub objects: Vec<Range<usize>>,
}

/// What a line that starts outside every value is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Line {
    /// `[[objects]]`, with space and a comment allowed around it.
    ObjectsHeader,
    /// Another table's header.
    OtherHeader,
    /// A root key naming `objects` (`objects = [...]`): the head's own, unless there are
    /// `[[objects]]` tables too.
    ObjectsKey,
    /// A header naming `objects` in a way the cut does not follow.
    Unsure,
    /// Anything else: a key, a comment, a blank line.
    Body,
}

impl Line {
    fn is_header(self) -> bool {
        matches!(self, Line::ObjectsHeader | Line::OtherHeader)
    }
}

impl<'a> Sections<'a> {
    /// `text` cut, or `None` where it must be parsed whole.
    pub fn of(text: &'a str) -> Option<Sections<'a>> {
        let lines = line_kinds(text)?;
        let has = |kind: Line| lines.iter().any(|&(_, line)| line == kind);
        if has(Line::Unsure) || has(Line::ObjectsHeader) && has(Line::ObjectsKey) {
            return None;
        }
        if !has(Line::ObjectsHeader) {
            return Some(Sections { head: Cow::Borrowed(text), objects: Vec::new() });
        }
        let (mut head, mut objects) = (String::new(), Vec::new());
        // The run being gathered: where it starts, and how many tables it has.
        let mut run: Option<(usize, usize)> = None;
        let mut in_objects = false;
        let ends = lines.iter().map(|&(start, _)| start).skip(1).chain([text.len()]);
        for (&(start, line), end) in lines.iter().zip(ends) {
            if line.is_header() {
                in_objects = line == Line::ObjectsHeader;
                if let Some((first, count)) = run {
                    if !in_objects || count == OBJECTS_PER_RUN {
                        objects.push(first..start);
                        run = None;
                    }
                }
                if in_objects {
                    run = Some(run.map_or((start, 1), |(first, count)| (first, count + 1)));
                }
            }
            let lines_text = &text[start..end];
            if in_objects {
                head.extend(lines_text.matches('\n').map(|_| '\n'));
            } else {
                head.push_str(lines_text);
            }
        }
        if let Some((first, _)) = run {
            objects.push(first..text.len());
        }
        Some(Sections { head: Cow::Owned(head), objects })
    }
}

/// Where each line that starts outside every value starts, and what it is (a value's own
/// lines belong to the line it starts on); `None` where a string or bracket is left open.
fn line_kinds(text: &str) -> Option<Vec<(usize, Line)>> {
    let bytes = text.as_bytes();
    let mut lines = Vec::new();
    let mut in_root = true;
    let (mut depth, mut i) = (0usize, 0);
    let mut line_start = Some(0);
    while i < bytes.len() {
        if let Some(start) = line_start.take() {
            let end = text[start..].find('\n').map_or(text.len(), |n| start + n);
            let line = match classify(&text[start..end]) {
                Line::Body if in_root && names_objects(&text[start..end]) => Line::ObjectsKey,
                line => line,
            };
            in_root &= !line.is_header();
            lines.push((start, line));
        }
        match bytes[i] {
            b'#' => i = text[i..].find('\n').map_or(bytes.len(), |n| i + n),
            b'"' | b'\'' => i = string_end(bytes, i)?,
            b'[' | b'{' => {
                depth += 1;
                i += 1;
            }
            b']' | b'}' => {
                depth = depth.checked_sub(1)?;
                i += 1;
            }
            b'\n' => {
                i += 1;
                if depth == 0 && i < bytes.len() {
                    line_start = Some(i);
                }
            }
            _ => i += 1,
        }
    }
    (depth == 0).then_some(lines)
}

/// The byte after the string starting at `start` (a quote), or `None` if it is not closed
/// (a single-line string at its line's end, a multi-line one at the text's).
fn string_end(bytes: &[u8], start: usize) -> Option<usize> {
    let quote = bytes[start];
    let escapes = quote == b'"';
    let multi = bytes[start..].starts_with(&[quote; 3]);
    let mut i = start + if multi { 3 } else { 1 };
    while i < bytes.len() {
        match bytes[i] {
            b'\\' if escapes && !multi && bytes.get(i + 1) == Some(&b'\n') => return None,
            b'\\' if escapes => i += 2,
            b'\n' if !multi => return None,
            q if q == quote && !multi => return Some(i + 1),
            q if q == quote && bytes[i..].starts_with(&[quote; 3]) => {
                // Up to two quotes may end the content just before the closing three.
                let run = bytes[i..].iter().take_while(|&&b| b == quote).count();
                return Some(i + run);
            }
            _ => i += 1,
        }
    }
    None
}

/// What a line that starts outside every value is, by its first characters.
fn classify(line: &str) -> Line {
    let code = line.trim_start();
    if !code.starts_with('[') {
        return Line::Body;
    }
    let bare = code.split('#').next().unwrap_or_default().trim_end();
    let inner = bare.strip_prefix("[[").and_then(|s| s.strip_suffix("]]")).map(str::trim);
    match inner {
        Some("objects") => Line::ObjectsHeader,
        _ if bare.contains("objects") => Line::Unsure,
        _ => Line::OtherHeader,
    }
}

/// Whether a root key line defines `objects` (`objects = [...]`, `"objects".x = ...`).
fn names_objects(line: &str) -> bool {
    let key = line.trim_start().trim_start_matches(['"', '\'']);
    key.starts_with("objects")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cut(text: &str) -> (String, Vec<&str>) {
        let s = Sections::of(text).unwrap_or_else(|| panic!("declined: {text:?}"));
        (s.head.into_owned(), s.objects.iter().map(|r| &text[r.clone()]).collect())
    }

    #[test]
    fn objects_leave_the_head_and_its_lines_stay_where_they_were() {
        let text = "# a scene\n[image]\nwidth = 4\n[[objects]]\nmesh = \"cube\" # [[x]]\n\
                    [[lights]]\nkind = \"point\"\n  [[ objects ]]  # two\nmesh = \"sphere\"\n";
        let (head, objects) = cut(text);
        assert_eq!(head, "# a scene\n[image]\nwidth = 4\n\n\n[[lights]]\nkind = \"point\"\n\n\n");
        assert_eq!(
            objects,
            ["[[objects]]\nmesh = \"cube\" # [[x]]\n", "  [[ objects ]]  # two\nmesh = \"sphere\"\n"]
        );
        let (head, objects) = cut("[image]\nwidth = 4\n");
        assert_eq!((head.as_str(), objects.len()), ("[image]\nwidth = 4\n", 0));
    }

    #[test]
    fn runs_hold_at_most_a_run_of_objects() {
        let n = 2 * OBJECTS_PER_RUN + 1;
        let text = "[[objects]]\nmesh = \"cube\"\n".repeat(n);
        let (head, objects) = cut(&text);
        assert_eq!(head, "\n".repeat(2 * n));
        let counts: Vec<usize> = objects.iter().map(|r| r.matches("[[objects]]").count()).collect();
        assert_eq!(counts, [OBJECTS_PER_RUN, OBJECTS_PER_RUN, 1]);
        assert_eq!(objects.concat(), text);
    }

    #[test]
    fn headers_inside_values_are_no_headers() {
        let text = "[[objects]]\nmesh = \"\"\"\n[[lights]]\n\"\"\"\ntranslate = [\n[1],\n]\n\
                    material = '''\n[image]'''\nweld = \"\\\"[x]\"\n";
        let (head, objects) = cut(text);
        assert_eq!((head, objects), ("\n".repeat(10), vec![text]));
    }

    #[test]
    fn what_the_cut_does_not_follow_is_parsed_whole() {
        for text in [
            "[[objects]]\nmesh = \"cube\"\n[objects.x]\n",
            "[[\"objects\"]]\nmesh = \"cube\"\n",
            "objects = []\n[[objects]]\nmesh = \"cube\"\n",
            "[[objects]]\nmesh = \"cube\n",
            "[[objects]]\ntranslate = [1, 2\n",
            "[[objects]]\nmesh = '''cube\n",
        ] {
            assert_eq!(Sections::of(text), None, "{text:?}");
        }
        // Without [[objects]] tables, a root `objects` key is the head's.
        assert_eq!(cut("objects = [{ mesh = \"cube\" }]\n").1.len(), 0);
    }
}
