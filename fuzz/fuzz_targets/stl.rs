#![no_main]
//! Mesh loader: `.stl` bytes must load (into a mesh that passes `Mesh::check`) or fail.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("vkshade-fuzz-{}.stl", std::process::id()));
    std::fs::write(&path, data).unwrap();
    if let Ok(loaded) = vkshade::mesh::load(&path, &vkshade::mesh::LoadOptions::crease(30.0)) {
        loaded.mesh.check().unwrap();
    }
});
