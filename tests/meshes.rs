//! The mesh formats end to end: `vkshade render` reads PLY and STL as it reads OBJ, and a bad
//! file of any format gets one line naming the file and where, and a non-zero exit.

mod common;

use common::{stderr, vkshade};

/// Renders `mesh` (a path under `tests/data/`); returns the PNG file.
fn render(mesh: &str, dir: &std::path::Path) -> Vec<u8> {
    let path = common::data(mesh);
    let out = format!("{}.png", mesh.replace('/', "-"));
    let args = ["render", path.to_str().unwrap(), "--size", "96x72", "-o", &out];
    let o = vkshade(&args, dir);
    assert!(o.status.success(), "vkshade {args:?} failed: {}", stderr(&o));
    std::fs::read(dir.join(&out)).unwrap()
}

#[test]
fn a_ply_renders_like_the_obj_it_was_converted_from() {
    let dir = common::scratch("meshes-ply");
    assert!(render("ply/cow.ply", &dir) == render("meshes/cow.obj", &dir));
}

#[test]
fn a_binary_stl_whose_header_says_solid_renders_welded() {
    let dir = common::scratch("meshes-stl");
    // Welded, the STL's teapot is the OBJ's teapot with `weld = true`, which differs from the
    // OBJ as it is (its seams).
    let scene = format!(
        "[image]\nwidth = 96\nheight = 72\n[[objects]]\nmesh = {:?}\nweld = true\n",
        common::data("meshes/teapot.obj").to_str().unwrap()
    );
    std::fs::write(dir.join("welded.toml"), scene).unwrap();
    let o = vkshade(&["render", "welded.toml", "-o", "welded.png"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let stl = render("stl/teapot.stl", &dir);
    assert!(stl == std::fs::read(dir.join("welded.png")).unwrap(), "the STL is the welded OBJ");
    assert!(stl != render("meshes/teapot.obj", &dir), "welding changes the teapot");
}

#[test]
fn bad_files_of_every_format_are_one_line_errors_naming_the_file() {
    let dir = common::scratch("meshes-bad");
    for (name, bytes, says) in [
        ("bad.ply", &b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n"[..], "bad.ply:"),
        ("bad.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0", "the file ends early"),
        ("bad.stl", b"solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\n", "bad.stl:"),
        ("bad.stl", &[7u8; 90][..], "need"),
    ] {
        std::fs::write(dir.join(name), bytes).unwrap();
        let o = vkshade(&["render", name, "-o", "x.png"], &dir);
        let err = stderr(&o);
        assert!(!o.status.success(), "{name} rendered");
        assert!(err.contains(says), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
