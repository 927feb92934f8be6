#![no_main]
//! Scene and job loaders: TOML text must load or fail, never panic or hang.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = vkshade::scene::parse(text, None);
    let path = std::env::temp_dir().join(format!("vkshade-fuzz-{}.toml", std::process::id()));
    std::fs::write(&path, data).unwrap();
    let source = vkshade::job::JobSource { input: Some(path.display().to_string()), ..Default::default() };
    let _ = vkshade::job::load(&source);
});
