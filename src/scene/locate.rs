//! Finds where a key of a TOML document is written, so that an error found after
//! deserialisation (a negative shininess, a cone wider than 90°) can still name its line.

use std::fmt;

use toml::de::{DeTable, DeValue};

/// A path to a value in a document: `lights[2].cutoff`, `materials.gold.shininess`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(Vec<Segment>);

#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    Key(String),
    Index(usize),
}

impl KeyPath {
    /// The path of a top-level key.
    pub fn root(key: &str) -> KeyPath {
        KeyPath(vec![Segment::Key(key.to_string())])
    }

    /// This path extended by `key`.
    pub fn key(&self, key: &str) -> KeyPath {
        let mut p = self.clone();
        p.0.push(Segment::Key(key.to_string()));
        p
    }

    /// This path extended by array index `index`.
    pub fn index(&self, index: usize) -> KeyPath {
        let mut p = self.clone();
        p.0.push(Segment::Index(index));
        p
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// 1-based (line, column) of the value at `path` in `text`; of its nearest existing parent
/// when the value itself is absent (a missing required key).
pub fn locate(text: &str, path: &KeyPath) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&DeValue> = None;
    for segment in &path.0 {
        let next = match segment {
            Segment::Key(k) => table.and_then(|t| t.get(k.as_str())),
            Segment::Index(n) => value.and_then(|v| v.as_array()).and_then(|a| a.get(*n)),
        };
        let Some(next) = next else { break };
        span = Some(next.span());
        value = Some(next.get_ref());
        table = next.get_ref().as_table();
    }
    span.map(|s| line_column(text, s.start))
}

/// 1-based (line, column) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |nl| before.len() - nl - 1) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "[image]\nwidth = 4\n\n[[lights]]\nkind = \"point\"\n\n[[lights]]\nkind = \"spot\"\ncutoff = 120\n\n[materials.gold]\nshininess = -1\n";

    #[test]
    fn finds_nested_keys() {
        assert_eq!(locate(DOC, &KeyPath::root("image").key("width")), Some((2, 9)));
        let cutoff = KeyPath::root("lights").index(1).key("cutoff");
        assert_eq!(cutoff.to_string(), "lights[1].cutoff");
        assert_eq!(locate(DOC, &cutoff), Some((9, 10)));
        let shininess = KeyPath::root("materials").key("gold").key("shininess");
        assert_eq!(locate(DOC, &shininess), Some((12, 13)));
    }

    #[test]
    fn a_missing_key_points_at_its_parent() {
        let missing = KeyPath::root("lights").index(1).key("position");
        let (line, _) = locate(DOC, &missing).unwrap();
        assert!((7..=9).contains(&line), "line {line}");
    }
}
