//! Wavefront MTL: the material libraries an OBJ's `mtllib` lines name, parsed here (into
//! tobj's `Material`, which [`crate::shading::material::Material::from_mtl`] maps) and checked so that
//! a bad statement is an error naming the MTL file and line. Not by tobj: tobj 4.0 panics on
//! `Kd 0.5`, a one-value colour the spec allows, and this way no panic is possible.

use std::path::{Path, PathBuf};

use super::assemble::warning;
use crate::error::InputError;

/// What a `mtllib` line loaded: materials, tobj's name → index map, and unreadable files.
#[derive(Default)]
pub(super) struct Library {
    pub materials: Vec<tobj::Material>,
    pub names: Vec<(String, usize)>,
    pub warnings: Vec<String>,
    /// The MTL files read.
    pub files: Vec<PathBuf>,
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
        let bytes = match crate::input::read(&mtl_path, crate::input::Limit::Material) {
            Ok(bytes) => bytes,
            Err(e) => {
                let why = InputError::cannot_read("", &e).message;
                let message = format!("mtllib {file}: {why}");
                library.warnings.push(warning(obj, line, message));
                continue;
            }
        };
        crate::input::check_utf8(&bytes).map_err(|e| InputError::cannot_read(&mtl_path, &e))?;
        library.files.push(mtl_path.clone());
        let mut warnings = Vec::new();
        let materials =
            parse_mtl_checked(&super::text(&bytes), &mut warnings).map_err(|e| e.in_file(&mtl_path))?;
        library.warnings.extend(warnings.into_iter().map(|(line, m)| warning(&mtl_path, Some(line), m)));
        let offset = library.materials.len();
        library.names.extend(materials.iter().enumerate().map(|(i, m)| (m.name.clone(), i + offset)));
        library.materials.extend(materials);
    }
    Ok(library)
}

/// The materials of MTL text, as tobj 4.0 would read them where it reads them at all: colours
/// (`Ka`, `Kd`, `Ks`, `Ke`) of one value are a grey, `d -halo f` is `d f`, statements before
/// the first `newmtl` and unknown ones are ignored, and a statement tobj would reject (or
/// panic on) is an error with its line.
///
/// Each value vkshade cannot shade with — a colour that is not finite and
/// non-negative, a shininess that is not finite and `>= 0` — left out (so the default grey
/// plastic's value is used, as for a field the file omits) with a warning `(line, message)`,
/// as the scene's own checks would refuse it (a caller may treat warnings as errors).
fn parse_mtl_checked(
    text: &str,
    warnings: &mut Vec<(usize, String)>,
) -> Result<Vec<tobj::Material>, InputError> {
    let mut materials: Vec<tobj::Material> = Vec::new();
    let mut orphan = tobj::Material::default();
    for (i, line) in text.lines().enumerate() {
        let fail = |message: String| InputError::new(message).at(i + 1, None);
        let mut words = line.split_whitespace();
        let keyword = words.next().unwrap_or("");
        // Up to a `#` token: tobj would try to parse a trailing comment as numbers.
        let values: Vec<&str> = words.take_while(|w| !w.starts_with('#')).collect();
        let m = materials.last_mut().unwrap_or(&mut orphan);
        let number = |v: &str| v.parse::<f32>().expect("checked");
        match keyword {
            // Not `Tf`: tobj keeps it as unparsed text, and vkshade does not use it.
            "Ka" | "Kd" | "Ks" | "Ke" => {
                check_numbers(&values, keyword, line).map_err(|e| fail(e.to_string()))?;
                let rgb = match values[..] {
                    [v] => [number(v); 3],
                    [r, g, b, ..] => [number(r), number(g), number(b)],
                    _ => return Err(fail(format!("{keyword} needs 1 or 3 numbers (r g b)"))),
                };
                if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
                    let why = "colours must be finite and non-negative; using the default";
                    warnings.push((i + 1, format!("`{}`: {why}", line.trim())));
                    continue;
                }
                match keyword {
                    "Ka" => m.ambient = Some(rgb),
                    "Kd" => m.diffuse = Some(rgb),
                    "Ks" => m.specular = Some(rgb),
                    _ => m.emissive = Some(rgb),
                }
            }
            "Ns" | "Ni" | "d" | "illum" => {
                let values = if keyword == "d" && values.first() == Some(&"-halo") {
                    &values[1..]
                } else {
                    &values[..]
                };
                check_numbers(values, keyword, line).map_err(|e| fail(e.to_string()))?;
                let Some(&v) = values.first() else {
                    return Err(fail(format!("{keyword} needs a number")));
                };
                if keyword == "Ns" && !(number(v).is_finite() && number(v) >= 0.0) {
                    let why = "the shininess must be finite and >= 0; using the default";
                    warnings.push((i + 1, format!("`{}`: {why}", line.trim())));
                    continue;
                }
                match keyword {
                    "Ns" => m.shininess = Some(number(v)),
                    "Ni" => m.optical_density = Some(number(v)),
                    "d" => m.dissolve = Some(number(v)),
                    _ => m.illumination_model = Some(v.parse().expect("checked")),
                }
            }
            "newmtl" | "map_Ka" | "map_Kd" | "map_Ks" | "map_Ns" | "map_ns" | "map_NS" | "map_d"
            | "map_Bump" | "map_bump" | "bump"
                if line.trim()[keyword.len()..].trim().is_empty() =>
            {
                return Err(fail(format!("{keyword} needs a name")));
            }
            "newmtl" => {
                let name = line.trim_start()["newmtl".len()..].trim();
                materials.push(tobj::Material { name: name.to_string(), ..Default::default() });
            }
            // Texture maps and the rest: vkshade uses none of them.
            _ => {}
        }
    }
    Ok(materials)
}

/// Checks that the values of an MTL statement are numbers tobj accepts.
fn check_numbers(values: &[&str], keyword: &str, line: &str) -> Result<(), NumberError> {
    if let Some(&form @ ("spectral" | "xyz")) = values.first() {
        return Err(NumberError::Form { keyword: keyword.to_string(), form: form.to_string() });
    }
    let is_number =
        |v: &&str| if keyword == "illum" { v.parse::<u8>().is_ok() } else { v.parse::<f32>().is_ok() };
    match values.iter().find(|v| !is_number(v)) {
        Some(bad) => Err(NumberError::NotANumber { value: bad.to_string(), line: line.trim().to_string() }),
        None => Ok(()),
    }
}

/// Why the values of an MTL statement are not numbers tobj accepts.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
enum NumberError {
    /// A colour as a spectrum or in XYZ, which vkshade does not read.
    #[error("`{keyword} {form}` is not supported; give `{keyword} r g b`")]
    Form {
        /// The statement's keyword (`Kd`).
        keyword: String,
        /// `spectral` or `xyz`.
        form: String,
    },
    /// A value that does not parse.
    #[error("cannot parse `{value}` as a number in `{line}`")]
    NotANumber {
        /// The value.
        value: String,
        /// The statement, trimmed.
        line: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_vkshade_cannot_shade_with_are_warned_about_and_left_at_the_default() {
        let mut warnings = Vec::new();
        let text = "newmtl a\nKd -1\nNs inf\nKs 0.5\nKa nan 0 0\nNs 8\n";
        let materials = parse_mtl_checked(text, &mut warnings).unwrap();
        let m = &materials[0];
        assert_eq!((m.diffuse, m.ambient, m.specular, m.shininess), (None, None, Some([0.5; 3]), Some(8.0)));
        let lines: Vec<usize> = warnings.iter().map(|(line, _)| *line).collect();
        assert_eq!(lines, [2, 3, 5]);
        assert!(warnings[1].1.contains("`Ns inf`: the shininess must be finite and >= 0"), "{warnings:?}");
    }
}
