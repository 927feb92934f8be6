//! Tests of [`super`]: conventions, errors, warnings and the write → read round trip.

use super::*;

const IDENTITY: &str = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";

/// Frame 0 of NeRF's synthetic `lego/transforms_train.json`, with its unused `rotation` key.
const LEGO: &str = r#"{
    "camera_angle_x": 0.6911112070083618,
    "frames": [{
        "file_path": "./train/r_0",
        "rotation": 0.012566370614359171,
        "transform_matrix": [
            [-0.9999021887779236, 0.004192245192825794, -0.013345719315111637, -0.05379832163453102],
            [-0.013988681137561798, -0.2996590733528137, 0.95394366979599, 3.845470428466797],
            [-4.656612873077393e-10, 0.9540371894836426, 0.29968830943107605, 1.2080823183059692],
            [0.0, 0.0, 0.0, 1.0]
        ]
    }]
}"#;

fn parse_str(text: &str, size: Option<(u32, u32)>) -> Result<Transforms, InputError> {
    parse(text, Path::new("t.json"), size)
}

/// A file with `top` keys at the top level and one identity frame with `frame` keys.
fn one_frame(top: &str, frame: &str) -> String {
    let sep = |s: &str| if s.is_empty() { String::new() } else { format!("{s},") };
    format!(
        r#"{{{} "frames": [{{{} "file_path": "a.png", "transform_matrix": {IDENTITY}}}]}}"#,
        sep(top),
        sep(frame)
    )
}

fn view(text: &str, size: Option<(u32, u32)>) -> TransformsView {
    parse_str(text, size).unwrap().views.remove(0)
}

#[test]
fn nerf_synthetic_reads_with_the_size_given() {
    let v = view(LEGO, Some((800, 800)));
    let expected_fx = 400.0 / (0.5f64 * 0.6911112070083618).tan();
    assert_eq!((v.fx, v.fy), (expected_fx, expected_fx));
    assert!((v.fx - 1111.111).abs() < 1e-3, "{}", v.fx);
    assert_eq!((v.cx, v.cy, v.width, v.height), (399.5, 399.5, 800, 800));
    assert_eq!(v.file_path, "./train/r_0");
    assert_eq!(v.camera_to_world[1][3], 3.845470428466797);
    let e = parse_str(LEGO, None).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("frames[0].w"));
    assert!(e.message.contains("no size was given"), "{e}");
}

#[test]
fn principal_point_moves_half_a_pixel_to_opencv() {
    let centre = view(&one_frame(r#""w": 800, "h": 600, "fl_x": 500"#, ""), None);
    assert_eq!((centre.cx, centre.cy), (399.5, 299.5), "the centre of 800 pixels is (800 - 1) / 2");
    let given = view(&one_frame(r#""w": 800, "h": 600, "fl_x": 500, "cx": 400, "cy": 300"#, ""), None);
    assert_eq!((given.cx, given.cy), (399.5, 299.5));
    let off = view(&one_frame(r#""w": 800, "h": 600, "fl_x": 500, "cx": 100, "cy": 0"#, ""), None);
    assert_eq!((off.cx, off.cy, off.fy), (99.5, -0.5, 500.0));
}

#[test]
fn a_new_size_scales_corner_based_coordinates() {
    let text = one_frame(r#""w": 800, "h": 600, "fl_x": 500, "fl_y": 400, "cx": 100"#, "");
    let v = view(&text, Some((400, 300)));
    assert_eq!((v.width, v.height, v.fx, v.fy), (400, 300, 250.0, 200.0));
    // (99.5 + 0.5) / 2 − 0.5, not 99.5 / 2: the left edge stays the left edge.
    assert_eq!(v.cx, 49.5);
    assert_eq!(v.cy, 149.5, "the default centre stays the centre: (300 − 1) / 2");
    assert_eq!(view(&text, Some((800, 600))), view(&text, None), "the file's own size changes nothing");
}

#[test]
fn per_frame_intrinsics_win_key_by_key() {
    let top = r#""w": 80, "h": 60, "fl_x": 50, "cx": 10"#;
    let v = view(&one_frame(top, r#""fl_x": 70, "cy": 20"#), None);
    assert_eq!((v.fx, v.fy, v.cx, v.cy), (70.0, 70.0, 9.5, 19.5));
    let angle = view(&one_frame(top, r#""camera_angle_x": 1.5707963267948966"#), None);
    assert!((angle.fx - 40.0).abs() < 1e-12, "90° over 80 pixels: {}", angle.fx);
    let sized = view(&one_frame(top, r#""w": 160, "h": 120"#), None);
    assert_eq!((sized.width, sized.height, sized.cx, sized.cy), (160, 120, 9.5, 59.5));
}

#[test]
fn bad_files_name_the_file_and_the_key() {
    let sized = r#""w": 8, "h": 8, "fl_x": 5"#;
    let matrix = |m: &str| one_frame(sized, "").replace(IDENTITY, m);
    let cases: Vec<(String, &str, &str)> = vec![
        (r#"{"frames": []}"#.into(), "frames", "no frames"),
        ("{}".into(), "frames", "no frames"),
        (r#"{"frames": 3}"#.into(), "frames", "a list"),
        (r#"{"frames": [3]}"#.into(), "frames[0]", "an object"),
        (one_frame(r#""w": 8, "h": 8"#, ""), "frames[0].fl_x", "no focal length"),
        (one_frame(r#""fl_x": 5"#, ""), "frames[0].w", "unknown size"),
        (one_frame(r#""w": 8, "fl_x": 5"#, ""), "frames[0].h", "missing"),
        (one_frame(sized, r#""fl_x": -1"#), "frames[0].fl_x", "positive"),
        (one_frame(r#""w": 8, "h": 8, "fl_x": 0"#, ""), "fl_x", "positive"),
        (one_frame(sized, r#""fl_y": "a""#), "frames[0].fl_y", "finite number"),
        (one_frame(r#""w": 8.5, "h": 8, "fl_x": 5"#, ""), "w", "whole number"),
        (one_frame(r#""w": 8, "h": 8, "camera_angle_x": 4"#, ""), "camera_angle_x", "below π"),
        (one_frame(sized, "").replace(r#""file_path": "a.png","#, ""), "frames[0].file_path", "missing"),
        (matrix("[[1,0,0,0],[0,1,0,0],[0,0,1,0]]"), "frames[0].transform_matrix", "got 3 rows"),
        (matrix("[[1,0,0,0],[0,1,0],[0,0,1,0],[0,0,0,1]]"), "frames[0].transform_matrix", "row 1"),
        (matrix(r#"[[1,0,0,0],[0,1,0,0],[0,0,1,"x"],[0,0,0,1]]"#), "frames[0].transform_matrix", "[2][3]"),
        (matrix("[[2,0,0,0],[0,2,0,0],[0,0,2,0],[0,0,0,1]]"), "frames[0].transform_matrix", "orthonormal"),
        (matrix("[[1,0,0,0],[0,1,0,0],[0,0,-1,0],[0,0,0,1]]"), "frames[0].transform_matrix", "reflection"),
        (matrix("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]"), "frames[0].transform_matrix", "last row"),
    ];
    for (text, key, words) in cases {
        let e = parse_str(&text, None).unwrap_err();
        assert_eq!(e.key.as_deref(), Some(key), "{text}: {e}");
        assert!(e.message.contains(words), "{text}: {e}");
        assert!(e.to_string().starts_with(&format!("t.json: {key}: ")), "{e}");
    }
}

#[test]
fn a_matrix_within_the_tolerance_is_rigid() {
    let nearly = "[[1.00004,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    assert!(
        parse_str(&one_frame(r#""w": 8, "h": 8, "fl_x": 5"#, "").replace(IDENTITY, nearly), None).is_ok()
    );
    let beyond = "[[1.0001,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    assert!(
        parse_str(&one_frame(r#""w": 8, "h": 8, "fl_x": 5"#, "").replace(IDENTITY, beyond), None).is_err()
    );
}

#[test]
fn not_json_says_line_and_column() {
    for (text, line, column) in
        [("{\n  \"frames\": [,]\n}", 2, 14), ("{\"fl_x\": 1e999, \"frames\": []}", 1, 14)]
    {
        let e = parse_str(text, None).unwrap_err();
        assert_eq!((e.line, e.column), (Some(line), Some(column)), "{e}");
        assert!(e.to_string().starts_with(&format!("t.json:{line}:{column}: not JSON: ")), "{e}");
        assert!(!e.message.contains(" at line "), "the position is said once: {e}");
    }
}

#[test]
fn distortion_is_one_warning_for_the_file() {
    let text = format!(
        r#"{{"w": 8, "h": 8, "fl_x": 5, "k1": 0.1, "k2": 0, "p2": 0.5, "frames": [
            {{"file_path": "a", "transform_matrix": {IDENTITY}, "p1": 0.2}},
            {{"file_path": "b", "transform_matrix": {IDENTITY}, "distortion_params": [0, 0.3]}}]}}"#
    );
    let t = parse_str(&text, None).unwrap();
    assert_eq!(t.views.len(), 2);
    assert_eq!(
        t.warnings,
        ["t.json: lens distortion is ignored (k1 = 0.1 in the top level): vkshade renders pinhole images"]
    );
    let fisheye = one_frame(r#""w": 8, "h": 8, "fl_x": 5, "camera_model": "OPENCV_FISHEYE", "k3": 0"#, "");
    assert_eq!(
        parse_str(&fisheye, None).unwrap().warnings,
        ["t.json: camera_model OPENCV_FISHEYE in the top level is read as a pinhole camera"]
    );
    let pinhole =
        one_frame(r#""w": 8, "h": 8, "fl_x": 5, "camera_model": "OPENCV", "k1": 0, "aabb_scale": 16"#, "");
    assert!(parse_str(&pinhole, None).unwrap().warnings.is_empty());
}

/// A camera-to-world matrix in f32 arithmetic, the way vkshade's cameras make them.
fn orbit(angle: f32, height: f32) -> [[f64; 4]; 4] {
    let (s, c) = angle.sin_cos();
    let m = [[c, 0.0, s, 4.0 * s], [0.0, 1.0, 0.0, height], [-s, 0.0, c, 4.0 * c], [0.0, 0.0, 0.0, 1.0]];
    m.map(|row| row.map(f64::from))
}

fn views(shared: bool) -> Vec<TransformsView> {
    (0..3u8)
        .map(|i| {
            let k = if shared { 0.0 } else { f32::from(i) * 0.37 };
            TransformsView {
                file_path: format!("frames/{i:03}.png"),
                fx: f64::from(555.555_f32 + k),
                fy: f64::from(555.1_f32 + k),
                cx: f64::from(319.5_f32 + k),
                cy: f64::from(0.1_f32 + k),
                width: 640 + u32::from(i) * u32::from(!shared),
                height: 480,
                camera_to_world: orbit(f32::from(i) * 0.7, 0.3),
                fov_y_degrees: shared.then_some(30.0),
                depth_file_path: (i == 1).then(|| format!("frames/{i:03}-depth.npy")),
                mask_path: (i == 2).then(|| format!("frames/{i:03}-mask.png")),
            }
        })
        .collect()
}

#[test]
fn what_vkshade_writes_it_reads_back_bit_for_bit() {
    for shared in [true, false] {
        let views = views(shared);
        let text = write(&views);
        let back = parse_str(&text, None).unwrap();
        assert_eq!(back.views, views, "shared intrinsics: {shared}\n{text}");
        assert!(back.warnings.is_empty());
        let json: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(json["camera_model"], "OPENCV");
        assert_eq!(json["k1"], 0.0);
        for key in ["fl_x", "fl_y", "cx", "cy", "w", "h"] {
            assert_eq!(json.get(key).is_some(), shared, "{key} at the top level: {shared}");
            assert_eq!(json["frames"][1].get(key).is_some(), !shared, "{key} per frame: {shared}");
        }
        assert_eq!(json["frames"][0]["cx"].as_f64().or(json["cx"].as_f64()), Some(320.0), "corner-based");
        assert_eq!(json["frames"][2]["file_path"], "frames/002.png");
        assert_eq!(json["frames"][1]["depth_file_path"], "frames/001-depth.npy", "nerfstudio's key");
        assert_eq!(json["frames"][2]["mask_path"], "frames/002-mask.png");
        assert!(json["frames"][0].get("depth_file_path").is_none(), "only where there is one");
    }
}

#[test]
fn any_f64_reads_back_within_an_ulp_of_its_size() {
    let mut views = views(false);
    views[0].cx = 123.456_789_012_345_67;
    views[0].fx = 1.0 / 3.0;
    let back = parse_str(&write(&views), None).unwrap().views;
    assert_eq!(back[0].fx, views[0].fx, "shortest round-trip printing and exact parsing");
    // x + 0.5 − 0.5 rounds twice; each rounding is half an ulp of a value of this size.
    assert!((back[0].cx - views[0].cx).abs() <= 2.0 * f64::EPSILON * 124.0, "{}", back[0].cx);
}

#[test]
fn saves_atomically_and_reads_from_disk() {
    let dir = std::env::temp_dir().join(format!("vkshade-transforms-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("transforms.json");
    save(&path, &views(true)).unwrap();
    assert_eq!(read(&path, None).unwrap().views, views(true));
    let missing = read(&dir.join("none.json"), None).unwrap_err().to_string();
    assert!(missing.contains("none.json"), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn paths_relative_to_the_json_directory() {
    let rel = |t: &str, b: &str| relative_path(Path::new(t), Path::new(b));
    assert_eq!(rel("out/frames/a.png", "out").as_deref(), Some("frames/a.png"));
    assert_eq!(rel("./out/a.png", "out/json/").as_deref(), Some("../a.png"));
    assert_eq!(rel("a.png", "").as_deref(), Some("a.png"), "a JSON file in the current directory");
    assert_eq!(rel("/data/x/a.png", "/data/y").as_deref(), Some("../x/a.png"));
    assert_eq!(rel("../a.png", "out").as_deref(), Some("../../a.png"));
    assert_eq!(rel("a.png", "../out"), None, "which directory `..` is depends on the file system");
    assert_eq!(rel("/data/a.png", "out"), None);
}
