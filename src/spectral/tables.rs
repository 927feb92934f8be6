//! The published tables, embedded as `tools/spectral-data/generate.py` wrote them into
//! `src/spectral/data/`, and read once. They are part of the build, not input: a malformed table
//! is a bug, and panics (the tests read every one).

use std::sync::LazyLock;

const CMF_CSV: &str = include_str!("data/cie1931_2deg_cmf.csv");
const ILLUMINANTS_CSV: &str = include_str!("data/illuminants.csv");
const CHECKER_CSV: &str = include_str!("data/colorchecker_babelcolor_average.csv");
const CHECKER_COLORIMETRY_CSV: &str = include_str!("data/colorchecker_babelcolor_average_srgb.csv");

/// A CSV table: `#` comment lines, one header line, then rows.
struct Csv {
    header: Vec<&'static str>,
    rows: Vec<Vec<&'static str>>,
}

fn parse(name: &str, text: &'static str) -> Csv {
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.is_empty());
    let header: Vec<_> = lines.next().unwrap_or_else(|| panic!("{name}: no header")).split(',').collect();
    let rows: Vec<Vec<_>> = lines.map(|l| l.split(',').collect()).collect();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), header.len(), "{name}: row {i} has {} cells", row.len());
    }
    Csv { header, rows }
}

fn number(name: &str, cell: &str) -> f64 {
    cell.parse().unwrap_or_else(|_| panic!("{name}: `{cell}` is not a number"))
}

/// The CIE 1931 2° colour-matching functions: (nm, x̄, ȳ, z̄), 360–830 nm at 1 nm.
pub(super) static CMF: LazyLock<Vec<[f64; 4]>> = LazyLock::new(|| {
    let csv = parse("cie1931_2deg_cmf.csv", CMF_CSV);
    csv.rows.iter().map(|r| std::array::from_fn(|k| number("cie1931_2deg_cmf.csv", r[k]))).collect()
});

/// A tabulated spectrum: its name and (nm, value) samples.
pub(super) struct Table {
    pub name: &'static str,
    pub samples: Vec<[f32; 2]>,
}

/// The illuminants, in the file's order, not normalised.
pub(super) static ILLUMINANTS: LazyLock<Vec<Table>> = LazyLock::new(|| {
    let csv = parse("illuminants.csv", ILLUMINANTS_CSV);
    let mut tables: Vec<Table> = Vec::new();
    for row in &csv.rows {
        let sample = [number("illuminants.csv", row[1]) as f32, number("illuminants.csv", row[2]) as f32];
        match tables.last_mut() {
            Some(t) if t.name == row[0] => t.samples.push(sample),
            _ => tables.push(Table { name: row[0], samples: vec![sample] }),
        }
    }
    tables
});

/// The 24 ColorChecker reflectances (BabelColor Average), in chart order, with the data set's
/// full names (`white 9.5 (.05 D)`).
pub(super) static CHECKER: LazyLock<Vec<Table>> = LazyLock::new(|| {
    let csv = parse("colorchecker_babelcolor_average.csv", CHECKER_CSV);
    (1..csv.header.len())
        .map(|k| Table {
            name: csv.header[k],
            samples: csv
                .rows
                .iter()
                .map(|r| {
                    let n = |c| number("colorchecker_babelcolor_average.csv", c) as f32;
                    [n(r[0]), n(r[k])]
                })
                .collect(),
        })
        .collect()
});

/// A patch's published colorimetry: xyY under D50, and the 8-bit sRGB derived from it.
pub(super) struct PatchColorimetry {
    #[cfg_attr(not(test), allow(dead_code))] // the tests check the order by it
    pub name: &'static str,
    #[cfg_attr(not(test), allow(dead_code))] // the tests check the spectra against it
    pub xyy_d50: [f64; 3],
    pub srgb8: [u8; 3],
}

/// The ColorChecker's published colorimetry, in chart order.
pub(super) static CHECKER_COLORIMETRY: LazyLock<Vec<PatchColorimetry>> = LazyLock::new(|| {
    let name = "colorchecker_babelcolor_average_srgb.csv";
    let csv = parse(name, CHECKER_COLORIMETRY_CSV);
    csv.rows
        .iter()
        .map(|r| PatchColorimetry {
            name: r[0],
            xyy_d50: std::array::from_fn(|k| number(name, r[1 + k])),
            srgb8: std::array::from_fn(|k| {
                r[4 + k].parse().unwrap_or_else(|_| panic!("{name}: `{}`", r[4 + k]))
            }),
        })
        .collect()
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_have_what_their_headers_promise() {
        assert_eq!(CMF.len(), 471);
        for (i, row) in CMF.iter().enumerate() {
            assert_eq!(row[0], 360.0 + i as f64, "CMF row {i}");
        }
        // ∫ȳ dλ of the 1 nm table (CIE 015:2018 gives 106.856 895 for 360–830 nm).
        let y: f64 = CMF.iter().map(|r| r[2]).sum::<f64>() - 0.5 * (CMF[0][2] + CMF[470][2]);
        assert!((y - 106.8569).abs() < 1e-3, "∫ȳ = {y}");
        let names: Vec<_> = ILLUMINANTS.iter().map(|t| t.name).collect();
        assert_eq!(names.len(), 16, "{names:?}");
        assert!(ILLUMINANTS.iter().all(|t| t.samples.len() >= 81));
        assert_eq!(CHECKER.len(), 24);
        assert!(CHECKER.iter().all(|t| t.samples.len() == 36));
        let names: Vec<_> = CHECKER_COLORIMETRY.iter().map(|p| p.name).collect();
        assert_eq!(names, CHECKER.iter().map(|t| t.name).collect::<Vec<_>>());
    }
}
