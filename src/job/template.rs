//! Output path templates: `out/{view:03}-{shininess}-{interpolation}.png`.
//!
//! The syntax, all of it:
//!
//! - `{name}` is replaced by the frame's value of `name`; a name is ASCII letters, digits,
//!   `_` and `-` (the characters of a TOML bare key, so a swept key's last segment is one).
//! - `{name:W}` pads the value to at least `W` characters with spaces; `{name:0W}` pads a
//!   number with zeros after its sign (`-05`). `W` is at most [`MAX_WIDTH`].
//! - Numbers are right-aligned and strings left-aligned, so that the files of a sweep list in
//!   numeric and in alphabetical order alike. Strings are never zero-padded.
//! - `{{` and `}}` are a literal `{` and `}`.
//!
//! Floats print in the shortest form that reads back to the same value (`20`, `0.25`), so the
//! file name shows the number the scene file gave. Outside `1e-6 <= |x| < 1e21` they switch
//! to exponent form (`1e-7`, `1e21`), the thresholds JavaScript uses, because the plain form of
//! `1e300` is a 301-character file name. Negative zero prints as `0`: it is the same value.
//!
//! A string value cannot leave its directory: `/`, `\`, NUL and other control characters
//! become `_`, and a value made only of dots (`..`) becomes underscores. A path value (a
//! transforms.json frame's `file_path` as `{name}`, [`path_value`]) keeps its folders, each
//! made safe the same way; one that is absolute or has a `..` has no path value.

use std::fmt;

use crate::error::InputError;

/// The largest width a placeholder may ask for: a file name is at most 255 bytes.
pub const MAX_WIDTH: usize = 255;

/// A parsed output path template.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    parts: Vec<Part>,
}

#[derive(Debug, Clone, PartialEq)]
enum Part {
    Literal(String),
    Field { name: String, width: usize, zero_pad: bool },
}

/// A frame's value for one placeholder.
#[derive(Debug, Clone, PartialEq)]
pub enum TemplateValue {
    /// An integer (the view index, a swept integer key): right-aligned, zero-paddable.
    Int(i64),
    /// A float, printed in its shortest round-trip form (`0.25`, `1e-7`): right-aligned,
    /// zero-paddable.
    Float(f64),
    /// A string (a view name, `"phong"`): left-aligned, never zero-padded, made safe for a
    /// file name (no `/`, control characters or all-dot values).
    Str(String),
    /// A relative path's folders and file name, joined by `/`, each made safe as a
    /// [`TemplateValue::Str`] is; left-aligned.
    Path(Vec<String>),
}

/// The extensions a transforms.json `file_path` names its image with, dropped from its path
/// value (a template gives its own).
const IMAGE_EXTENSIONS: [&str; 9] = ["png", "jpg", "jpeg", "exr", "npy", "webp", "tif", "tiff", "bmp"];

/// A transforms.json frame's `file_path` as a template value: its folders kept (`images/0001`
/// from `./images/0001.png`), `.` and empty components dropped, an image extension dropped.
/// `None` for a path that is absolute or has a `..` (it would lead out of the output's
/// folder), and for one with no name left.
pub fn path_value(file_path: &str) -> Option<TemplateValue> {
    let absolute = file_path.starts_with(['/', '\\']) || file_path.as_bytes().get(1) == Some(&b':');
    let mut parts: Vec<String> =
        file_path.split(['/', '\\']).filter(|p| !p.is_empty() && *p != ".").map(str::to_string).collect();
    if absolute || parts.iter().any(|p| p == "..") {
        return None;
    }
    let last = parts.last_mut()?;
    if let Some((stem, ext)) = last.rsplit_once('.') {
        if !stem.is_empty() && IMAGE_EXTENSIONS.contains(&ext.to_ascii_lowercase().as_str()) {
            *last = stem.to_string();
        }
    }
    Some(TemplateValue::Path(parts))
}

impl From<i64> for TemplateValue {
    fn from(v: i64) -> Self {
        TemplateValue::Int(v)
    }
}

impl From<f64> for TemplateValue {
    fn from(v: f64) -> Self {
        TemplateValue::Float(v)
    }
}

impl From<f32> for TemplateValue {
    /// Through the f32's own shortest form, so `0.1f32` names its file `0.1`, not
    /// `0.10000000149011612`.
    fn from(v: f32) -> Self {
        TemplateValue::Float(v.to_string().parse().unwrap_or(f64::from(v)))
    }
}

impl From<&str> for TemplateValue {
    fn from(v: &str) -> Self {
        TemplateValue::Str(v.to_string())
    }
}

/// What is wrong with a template; `at` is a 1-based character position in it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TemplateError {
    /// A `{` with no `}` after it (or another `{` before it).
    #[error("`{{` at character {at} is never closed (write `{{{{` for a literal brace)")]
    Unclosed {
        /// Where the `{` is.
        at: usize,
    },
    /// A single `}` outside a placeholder.
    #[error("`}}` at character {at} closes nothing (write `}}}}` for a literal brace)")]
    UnmatchedClose {
        /// Where the `}` is.
        at: usize,
    },
    /// A placeholder that is not `{name}`, `{name:W}` or `{name:0W}`.
    #[error("placeholder `{{{text}}}` at character {at}: {why}")]
    Malformed {
        /// Where its `{` is.
        at: usize,
        /// What is between the braces.
        text: String,
        /// What is wrong with it (a bad name character, a width over [`MAX_WIDTH`]).
        why: &'static str,
    },
    /// A well-formed placeholder whose name the job does not know.
    #[error("unknown placeholder `{{{name}}}`; known: {}", known.join(", "))]
    Unknown {
        /// The name as written.
        name: String,
        /// The names this job's frames have values for.
        known: Vec<String>,
    },
}

impl From<TemplateError> for InputError {
    fn from(e: TemplateError) -> Self {
        InputError::new(e.to_string())
    }
}

impl Template {
    /// Parses `text`; names are checked against the known ones by [`Template::check_names`].
    pub fn parse(text: &str) -> Result<Template, TemplateError> {
        let mut parts = Vec::new();
        let mut literal = String::new();
        let mut chars = text.chars().enumerate().peekable();
        while let Some((i, c)) = chars.next() {
            match c {
                '{' if chars.peek().is_some_and(|&(_, n)| n == '{') => {
                    chars.next();
                    literal.push('{');
                }
                '}' if chars.peek().is_some_and(|&(_, n)| n == '}') => {
                    chars.next();
                    literal.push('}');
                }
                '}' => return Err(TemplateError::UnmatchedClose { at: i + 1 }),
                '{' => {
                    let mut inner = String::new();
                    loop {
                        match chars.next() {
                            Some((_, '}')) => break,
                            Some((_, '{')) | None => return Err(TemplateError::Unclosed { at: i + 1 }),
                            Some((_, c)) => inner.push(c),
                        }
                    }
                    if !literal.is_empty() {
                        parts.push(Part::Literal(std::mem::take(&mut literal)));
                    }
                    parts.push(parse_field(&inner, i + 1)?);
                }
                c => literal.push(c),
            }
        }
        if !literal.is_empty() {
            parts.push(Part::Literal(literal));
        }
        Ok(Template { parts })
    }

    /// The placeholder names, in order of appearance, repeats included.
    pub fn placeholders(&self) -> impl Iterator<Item = &str> {
        self.parts.iter().filter_map(|p| match p {
            Part::Field { name, .. } => Some(name.as_str()),
            Part::Literal(_) => None,
        })
    }

    /// Whether `{name}` appears in it.
    pub fn uses(&self, name: &str) -> bool {
        self.placeholders().any(|n| n == name)
    }

    /// Fails on the first placeholder that is not in `known`, listing the known ones.
    pub fn check_names(&self, known: &[&str]) -> Result<(), TemplateError> {
        match self.placeholders().find(|name| !known.contains(name)) {
            Some(name) => Err(TemplateError::Unknown {
                name: name.to_string(),
                known: known.iter().map(|k| k.to_string()).collect(),
            }),
            None => Ok(()),
        }
    }

    /// The path for one frame. A name `lookup` does not know is left as `{name}`, visibly:
    /// [`Template::check_names`] is where unknown names are refused.
    pub fn render(&self, lookup: impl Fn(&str) -> Option<TemplateValue>) -> String {
        let mut out = String::new();
        for part in &self.parts {
            match part {
                Part::Literal(text) => out.push_str(text),
                Part::Field { name, width, zero_pad } => match lookup(name) {
                    Some(value) => push_value(&mut out, &value, *width, *zero_pad),
                    None => {
                        out.push('{');
                        out.push_str(name);
                        out.push('}');
                    }
                },
            }
        }
        out
    }
}

fn parse_field(inner: &str, at: usize) -> Result<Part, TemplateError> {
    let malformed = |why| TemplateError::Malformed { at, text: inner.to_string(), why };
    let (name, spec) = match inner.split_once(':') {
        Some((name, spec)) => (name, Some(spec)),
        None => (inner, None),
    };
    if name.is_empty() {
        return Err(malformed("no name"));
    }
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        return Err(malformed("a name is ASCII letters, digits, `_` and `-`"));
    }
    let (width, zero_pad) = match spec {
        None => (0, false),
        Some(spec) => {
            if spec.is_empty() || !spec.chars().all(|c| c.is_ascii_digit()) {
                return Err(malformed("a width is digits, with an optional leading 0 (`:3`, `:03`)"));
            }
            let width: usize = spec.parse().unwrap_or(usize::MAX);
            if width > MAX_WIDTH {
                return Err(malformed("a width is at most 255"));
            }
            (width, spec.len() > 1 && spec.starts_with('0'))
        }
    };
    Ok(Part::Field { name: name.to_string(), width, zero_pad })
}

fn push_value(out: &mut String, value: &TemplateValue, width: usize, zero_pad: bool) {
    match value {
        TemplateValue::Int(v) => push_number(out, &v.to_string(), width, zero_pad),
        TemplateValue::Float(v) => push_number(out, &format_float(*v), width, zero_pad),
        TemplateValue::Str(s) => push_text(out, &sanitize(s), width),
        TemplateValue::Path(parts) => {
            push_text(out, &parts.iter().map(|p| sanitize(p)).collect::<Vec<_>>().join("/"), width)
        }
    }
}

fn push_text(out: &mut String, s: &str, width: usize) {
    out.push_str(s);
    out.extend(std::iter::repeat_n(' ', width.saturating_sub(s.chars().count())));
}

fn push_number(out: &mut String, digits: &str, width: usize, zero_pad: bool) {
    let pad = width.saturating_sub(digits.len());
    let finite = digits.trim_start_matches('-').starts_with(|c: char| c.is_ascii_digit());
    if zero_pad && finite {
        let (sign, rest) = digits.split_at(usize::from(digits.starts_with('-')));
        out.push_str(sign);
        out.extend(std::iter::repeat_n('0', pad));
        out.push_str(rest);
    } else {
        // Spaces for `inf` and `NaN` too: `000inf` would read as a number.
        out.extend(std::iter::repeat_n(' ', pad));
        out.push_str(digits);
    }
}

/// The shortest text that reads back to `v` (see the module docs for the exponent range).
pub fn format_float(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let magnitude = v.abs();
    if magnitude.is_finite() && !(1e-6..1e21).contains(&magnitude) { format!("{v:e}") } else { v.to_string() }
}

fn sanitize(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c == '.') {
        return "_".repeat(s.len());
    }
    s.chars().map(|c| if c == '/' || c == '\\' || c.is_control() { '_' } else { c }).collect()
}

impl fmt::Display for Template {
    /// The template as it would be written, braces escaped.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for part in &self.parts {
            match part {
                Part::Literal(text) => f.write_str(&text.replace('{', "{{").replace('}', "}}"))?,
                Part::Field { name, width: 0, .. } => write!(f, "{{{name}}}")?,
                Part::Field { name, width, zero_pad } => {
                    write!(f, "{{{name}:{}{width}}}", if *zero_pad { "0" } else { "" })?
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(template: &str, values: &[(&str, TemplateValue)]) -> String {
        let t = Template::parse(template).unwrap();
        t.render(|name| values.iter().find(|(n, _)| *n == name).map(|(_, v)| v.clone()))
    }

    #[test]
    fn fills_placeholders_with_widths() {
        let values = [
            ("view", TemplateValue::Int(7)),
            ("shininess", TemplateValue::Float(20.0)),
            ("interpolation", "phong".into()),
        ];
        assert_eq!(render("out/{view:03}-{shininess}-{interpolation}.png", &values), "out/007-20-phong.png");
        assert_eq!(render("{view:4}|", &values), "   7|");
        assert_eq!(render("{view:0}|{view:1}", &values), "7|7");
        assert_eq!(render("{interpolation:8}|", &values), "phong   |");
        assert_eq!(render("{interpolation:08}|", &values), "phong   |", "strings are never zero-padded");
    }

    #[test]
    fn zero_padding_puts_the_sign_first() {
        assert_eq!(render("{v:04}", &[("v", TemplateValue::Int(-5))]), "-005");
        assert_eq!(render("{v:05}", &[("v", TemplateValue::Float(-0.25))]), "-0.25");
        assert_eq!(render("{v:06}", &[("v", TemplateValue::Float(-0.25))]), "-00.25");
        assert_eq!(render("{v:4}", &[("v", TemplateValue::Int(-5))]), "  -5");
        assert_eq!(render("{v:05}", &[("v", TemplateValue::Float(f64::INFINITY))]), "  inf");
        assert_eq!(render("{v:05}", &[("v", TemplateValue::Float(f64::NEG_INFINITY))]), " -inf");
    }

    #[test]
    fn floats_print_shortest() {
        let cases = [
            (20.0, "20"),
            (0.25, "0.25"),
            (-0.0, "0"),
            (0.1, "0.1"),
            (1e-6, "0.000001"),
            (1e-7, "1e-7"),
            (2.5e-8, "2.5e-8"),
            (1e20, "100000000000000000000"),
            (1e21, "1e21"),
            (-1e300, "-1e300"),
            (f64::NAN, "NaN"),
        ];
        for (v, text) in cases {
            assert_eq!(format_float(v), text, "{v:?}");
            if v.is_finite() {
                assert_eq!(text.parse::<f64>().unwrap(), v, "{text} reads back");
            }
        }
        assert_eq!(TemplateValue::from(0.1f32), TemplateValue::Float(0.1));
    }

    #[test]
    fn values_cannot_leave_their_directory() {
        let values = [("mesh", TemplateValue::from("../a/b\\c\0d")), ("up", "..".into())];
        assert_eq!(render("out/{mesh}.png", &values), "out/.._a_b_c_d.png");
        assert_eq!(render("out/{up}/x.png", &values), "out/__/x.png");
    }

    #[test]
    fn literal_braces_and_display() {
        let t = Template::parse("{{x}}-{view:03}-}}").unwrap();
        assert_eq!(t.render(|_| Some(TemplateValue::Int(1))), "{x}-001-}");
        assert_eq!(t.to_string(), "{{x}}-{view:03}-}}");
        assert_eq!(Template::parse(&t.to_string()).unwrap(), t);
    }

    #[test]
    fn malformed_templates_say_where() {
        let cases = [
            ("a{view", TemplateError::Unclosed { at: 2 }),
            ("a{b{c}}", TemplateError::Unclosed { at: 2 }),
            ("ab}c", TemplateError::UnmatchedClose { at: 3 }),
        ];
        for (text, error) in cases {
            assert_eq!(Template::parse(text).unwrap_err(), error, "{text}");
        }
        for text in [
            "{}",
            "{:3}",
            "{a b}",
            "{a/b}",
            "{v:}",
            "{v:x}",
            "{v:-3}",
            "{v:+3}",
            "{v:256}",
            "{v:99999999999999999999}",
        ] {
            let e = Template::parse(text).unwrap_err();
            assert!(matches!(e, TemplateError::Malformed { at: 1, .. }), "{text}: {e}");
        }
        assert!(Template::parse("{v:255}").is_ok());
        let message = Template::parse("x{v:x}").unwrap_err().to_string();
        assert_eq!(
            message,
            "placeholder `{v:x}` at character 2: a width is digits, with an optional leading 0 (`:3`, `:03`)"
        );
    }

    #[test]
    fn unknown_names_are_listed_against_the_known() {
        let t = Template::parse("{view}-{colour}-{view}").unwrap();
        assert_eq!(t.placeholders().collect::<Vec<_>>(), ["view", "colour", "view"]);
        let e = t.check_names(&["view", "frame", "mesh"]).unwrap_err();
        assert_eq!(e.to_string(), "unknown placeholder `{colour}`; known: view, frame, mesh");
        assert!(t.check_names(&["view", "colour"]).is_ok());
        assert_eq!(t.render(|_| None), "{view}-{colour}-{view}");
    }
}
