//! The job's frames: expansion order, scenes per frame, templates, and the checks made before
//! anything renders.

use super::*;
use crate::scene::keys::SceneKey;

fn value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}")).unwrap()["v"].clone()
}

fn sweep(scene: &Scene, key: &str, values: &[&str]) -> Sweep {
    Sweep {
        key: SceneKey::parse(key, scene).unwrap(),
        values: values.iter().map(|v| value(v)).collect(),
        origin: "test".into(),
    }
}

fn job(views: usize, sweeps: &[(&str, &[&str])], path: Option<&str>) -> Job {
    let scene = Scene::demo();
    let views = (0..views)
        .map(|i| View { name: format!("v{i}"), camera: scene.camera, size: None, file_path: None })
        .collect();
    let sweeps = sweeps.iter().map(|(k, v)| sweep(&scene, k, v)).collect();
    let outputs = Outputs { path: path.map(|p| Template::parse(p).unwrap()), ..Outputs::default() };
    Job {
        scene,
        views,
        sweeps,
        outputs,
        mesh_name: "demo".into(),
        inputs: Vec::new(),
        size_origin: Default::default(),
    }
}

#[test]
fn frames_are_views_times_values_view_major_last_sweep_fastest() {
    let j = job(
        2,
        &[
            ("materials.gold.shininess", &["1", "10", "100"]),
            ("shading.interpolation", &["\"faceted\"", "\"phong\""]),
        ],
        None,
    );
    assert_eq!(j.frame_count(), 12);
    assert_eq!(j.frame(0), FrameSpec { index: 0, view: 0, values: vec![0, 0] });
    assert_eq!(j.frame(1), FrameSpec { index: 1, view: 0, values: vec![0, 1] });
    assert_eq!(j.frame(2), FrameSpec { index: 2, view: 0, values: vec![1, 0] });
    assert_eq!(j.frame(7), FrameSpec { index: 7, view: 1, values: vec![0, 1] });
    let scene = j.scene_for(&j.frame(7), &mut MeshCache::default()).unwrap();
    assert_eq!(scene.shading.interpolation, Interpolation::Phong);
    assert_eq!(scene.materials.iter().find(|m| m.name == "gold").unwrap().shininess, 1.0);
    assert!(j.modes().contains(&Interpolation::Faceted));
}

#[test]
fn templates_name_views_frames_and_swept_values() {
    let j = job(
        2,
        &[("materials.gold.shininess", &["1", "0.25"]), ("shading.interpolation", &["\"gouraud\""])],
        Some("out/{view:03}-{shininess}-{interpolation}-{frame}-{mesh}.png"),
    );
    j.check().unwrap();
    assert_eq!(j.path_for(&j.frame(1)).unwrap(), "out/000-0.25-gouraud-1-demo.png");
    assert_eq!(j.path_for(&j.frame(2)).unwrap(), "out/001-1-gouraud-2-demo.png");
    assert_eq!(j.labels(&j.frame(1)), ["view 0: v0", "shininess = 0.25", "interpolation = gouraud"]);
    let one_view = job(1, &[("materials.gold.shininess", &["1"])], None);
    assert_eq!(one_view.labels(&one_view.frame(0)), ["shininess = 1"], "one view goes without saying");
}

#[test]
fn checks_before_rendering() {
    let collide = job(2, &[("materials.gold.shininess", &["1", "2"])], Some("out/{view}.png"));
    let e = collide.check().unwrap_err().to_string();
    assert!(e.contains("writes frames 0 and 1 to the same file `out/0.png`"), "{e}");
    let unknown = job(1, &[], Some("out/{viewpoint}.png"));
    assert!(unknown.check().unwrap_err().to_string().contains("unknown placeholder `{viewpoint}`"));
    let bad_value = job(1, &[("materials.gold.shininess", &["1", "-3"])], None);
    let e = bad_value.check().unwrap_err().to_string();
    assert!(
        e.contains("test: values[1] = -3: materials.gold.shininess: must be a finite number >= 0"),
        "{e}"
    );
    let empty = job(1, &[("materials.gold.shininess", &[])], None);
    assert!(empty.check().unwrap_err().to_string().contains("`values` is empty"));
    let twice = job(1, &[("materials.gold.shininess", &["1"]), ("materials.floor.shininess", &["2"])], None);
    assert!(twice.check().unwrap_err().to_string().contains("would both be `{shininess}`"));
    job(3, &[("materials.gold.shininess", &["1", "2"])], Some("out/{frame}.png")).check().unwrap();
}

#[test]
fn command_line_sweeps_parse_numbers_words_and_vectors() {
    let (key, values) = parse_sweep_arg("materials.default.shininess=1,10,100").unwrap();
    assert_eq!(key, "materials.default.shininess");
    assert_eq!(values, [value("1"), value("10"), value("100")]);
    let (_, values) = parse_sweep_arg("shading.interpolation=faceted,phong").unwrap();
    assert_eq!(values, [value("\"faceted\""), value("\"phong\"")]);
    let (_, values) = parse_sweep_arg("lights[0].intensity=[1, 0.5, 0],0.25").unwrap();
    assert_eq!(values, [value("[1, 0.5, 0]"), value("0.25")]);
    assert!(parse_sweep_arg("materials.x.shininess").unwrap_err().to_string().contains("KEY=VALUE"));
    assert!(parse_sweep_arg("k=1,,2").unwrap_err().to_string().contains("an empty value"));
    assert!(parse_sweep_arg("k=[1,2").unwrap_err().to_string().contains("unbalanced"));
    assert_eq!(value_text(&value("[0.8, 0.2, 0.2]")), "0.8, 0.2, 0.2");
    assert_eq!(value_text(&value("{ illuminant = \"A\", scale = 0.8 }")), "illuminant=A scale=0.8");
    assert_eq!(template_value(&value("[1, 0.5]")), TemplateValue::Str("1_0.5".into()));
}

#[test]
fn the_library_names_its_callers_values_in_its_own_words() {
    let sweeps = vec![("nope".to_string(), vec![toml::Value::Integer(1)])];
    let source = JobSource { input: Some("sphere".into()), sweeps, ..JobSource::default() };
    let e = load(&source).unwrap_err().to_string();
    assert!(e.starts_with("sweep: `nope` is not a value a sweep can set"), "{e}");
    for e in [JobError::ResumeWithoutManifest, JobError::Cancelled { written: 3 }] {
        assert!(!e.to_string().contains("--"), "{e}");
    }
}

#[test]
fn every_override_goes_in_before_the_scene_is_resolved() {
    let source = JobSource {
        input: Some("sphere".into()),
        size: Some((16, 12)),
        mode: Some(Interpolation::Faceted),
        samples: Some(4),
        ..JobSource::default()
    };
    let job = load(&source).unwrap();
    let (image, shading) = (&job.scene.image, &job.scene.shading);
    assert_eq!((image.width, image.height, image.samples), (16, 12, 4));
    assert_eq!(shading.interpolation, Interpolation::Faceted);
    assert_eq!(job.size_origin, load::SizeOrigin::Caller);
}
