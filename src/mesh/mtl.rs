//! Wavefront MTL: the material libraries an OBJ's `mtllib` lines name, normalised so that
//! tobj 4.0 can parse them (it panics on `Kd 0.5`, a one-value colour the spec allows) and
//! checked so that a bad statement is an error naming the MTL file and line.

use std::path::Path;

use super::obj::{catch_quietly, warning};
use crate::error::InputError;

/// What a `mtllib` line loaded: materials, tobj's name → index map, and unreadable files.
#[derive(Default)]
pub(super) struct Library {
    pub materials: Vec<tobj::Material>,
    pub names: Vec<(String, usize)>,
    pub warnings: Vec<String>,
}

/// Loads the MTL files a `mtllib` line names, relative to the OBJ's directory. An unreadable
/// file is a warning; one that does not parse is an error naming the MTL file and line.
pub(super) fn load_library(obj: &Path, line: Option<usize>, mtllib: &str) -> Result<Library, InputError> {
    let dir = obj.parent().unwrap_or(Path::new(""));
    // `mtllib a.mtl b.mtl` names two files, but one file name may contain spaces.
    let files: Vec<&str> =
        if dir.join(mtllib).is_file() { vec![mtllib] } else { mtllib.split_whitespace().collect() };
    let mut library = Library::default();
    for file in files {
        let mtl_path = dir.join(file);
        let bytes = match std::fs::read(&mtl_path) {
            Ok(bytes) => bytes,
            Err(e) => {
                let message = format!("mtllib {file}: cannot read: {e}");
                library.warnings.push(warning(obj, line, message));
                continue;
            }
        };
        let text = normalize_mtl(&String::from_utf8_lossy(&bytes)).map_err(|e| e.in_file(&mtl_path))?;
        let cannot_parse = |why: String| InputError::new(format!("cannot parse: {why}")).in_file(&mtl_path);
        let (materials, names) = catch_quietly(|| tobj::load_mtl_buf(&mut text.as_bytes()))
            .map_err(|panic| cannot_parse(format!("tobj panicked: {panic}")))?
            .map_err(|e| cannot_parse(e.to_string()))?;
        let offset = library.materials.len();
        library.names.extend(names.into_iter().map(|(name, i)| (name, i + offset)));
        library.materials.extend(materials);
    }
    Ok(library)
}

/// MTL text that tobj 4.0 parses without panicking, each statement on its original line:
/// colours (`Ka`, `Kd`, `Ks`, `Ke`) with one value are written out as three, `d -halo f`
/// as `d f`, and statements tobj would reject (or panic on) are errors with their line.
fn normalize_mtl(text: &str) -> Result<String, InputError> {
    let mut out = String::with_capacity(text.len() + 64);
    for (i, line) in text.lines().enumerate() {
        let fail = |message: String| InputError::new(message).at(i + 1, None);
        let mut words = line.split_whitespace();
        let keyword = words.next().unwrap_or("");
        // Up to a `#` token: tobj would try to parse a trailing comment as numbers.
        let values: Vec<&str> = words.take_while(|w| !w.starts_with('#')).collect();
        match keyword {
            // Not `Tf`: tobj keeps it as unparsed text, and vkshade does not use it.
            "Ka" | "Kd" | "Ks" | "Ke" => {
                check_numbers(&values, keyword, line).map_err(fail)?;
                match values[..] {
                    [v] => out.push_str(&format!("{keyword} {v} {v} {v}")),
                    [_, _, _, ..] => out.push_str(line),
                    _ => return Err(fail(format!("{keyword} needs 1 or 3 numbers (r g b)"))),
                }
            }
            "Ns" | "Ni" | "d" | "illum" => {
                let values = if keyword == "d" && values.first() == Some(&"-halo") {
                    &values[1..]
                } else {
                    &values[..]
                };
                check_numbers(values, keyword, line).map_err(fail)?;
                match values.first() {
                    Some(v) => out.push_str(&format!("{keyword} {v}")),
                    None => return Err(fail(format!("{keyword} needs a number"))),
                }
            }
            "newmtl" | "map_Ka" | "map_Kd" | "map_Ks" | "map_Ns" | "map_ns" | "map_NS" | "map_d"
            | "map_Bump" | "map_bump" | "bump"
                if line.trim()[keyword.len()..].trim().is_empty() =>
            {
                return Err(fail(format!("{keyword} needs a name")));
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// Checks that the values of an MTL statement are numbers tobj accepts.
fn check_numbers(values: &[&str], keyword: &str, line: &str) -> Result<(), String> {
    if let Some(&form @ ("spectral" | "xyz")) = values.first() {
        return Err(format!("`{keyword} {form}` is not supported; give `{keyword} r g b`"));
    }
    let is_number =
        |v: &&str| if keyword == "illum" { v.parse::<u8>().is_ok() } else { v.parse::<f32>().is_ok() };
    match values.iter().find(|v| !is_number(v)) {
        Some(bad) => Err(format!("cannot parse `{bad}` as a number in `{}`", line.trim())),
        None => Ok(()),
    }
}
