//! Compiles every `glsl/*.vert` and `glsl/*.frag` to SPIR-V in `$OUT_DIR/<file>.spv`.
//!
//! The compiler is shaderc's: by default its command-line driver `glslc` (override the path
//! with `GLSLC`), or, with the `shaderc` feature, the `shaderc` crate linked in. Either way a
//! shader error fails the build with the compiler's own message. The constants of
//! `src/shader_defines.rs` are passed as `-D` macros so that Rust stays their only source.

use std::path::{Path, PathBuf};

mod defines {
    #![allow(dead_code)]
    include!("src/shader_defines.rs");
}

fn main() {
    let glsl_dir = Path::new("glsl");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=glsl");
    println!("cargo:rerun-if-changed=src/shader_defines.rs");
    println!("cargo:rerun-if-env-changed=GLSLC");

    let mut sources: Vec<PathBuf> = std::fs::read_dir(glsl_dir)
        .unwrap_or_else(|e| fail(&format!("cannot read glsl/: {e}")))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("vert" | "frag")))
        .collect();
    sources.sort();
    for source in &sources {
        let name = source.file_name().unwrap().to_string_lossy();
        let stem = source.file_stem().unwrap().to_string_lossy();
        let ext = source.extension().unwrap().to_string_lossy();
        compile(source, &out_dir.join(format!("{name}.spv")), &[]);
        // A mode's shaders again with the pass outputs compiled in: `-g` the geometry passes,
        // `-t` the term passes, `-gt` both (src/vulkan/shader.rs picks the variant).
        if MODES.contains(&stem.as_ref()) {
            for (suffix, defines) in PASS_VARIANTS {
                compile(source, &out_dir.join(format!("{stem}{suffix}.{ext}.spv")), defines);
            }
        }
    }
}

/// The shaders of the interpolation modes, which have pass variants.
const MODES: [&str; 3] = ["faceted", "gouraud", "phong"];

/// File suffix and extra macros of each pass variant.
const PASS_VARIANTS: [(&str, &[&str]); 3] =
    [("-g", &["PASS_GEOMETRY"]), ("-t", &["PASS_TERMS"]), ("-gt", &["PASS_GEOMETRY", "PASS_TERMS"])];

fn fail(message: &str) -> ! {
    eprintln!("{message}");
    std::process::exit(1);
}

#[cfg(not(feature = "shaderc"))]
fn compile(source: &Path, output: &Path, extra: &[&str]) {
    use std::process::Command;
    let glslc = std::env::var("GLSLC").unwrap_or_else(|_| "glslc".to_string());
    let mut cmd = Command::new(&glslc);
    cmd.arg("--target-env=vulkan1.0").arg("-O").arg("-Werror").arg("-Iglsl");
    for (name, value) in defines::SHADER_DEFINES {
        cmd.arg(format!("-D{name}={value}"));
    }
    for name in extra {
        cmd.arg(format!("-D{name}"));
    }
    cmd.arg("-o").arg(output).arg(source);
    let result = cmd.output().unwrap_or_else(|e| {
        fail(&format!(
            "cannot run `{glslc}` ({e}): install shaderc's compiler with `apt-get install glslc`, \
             set GLSLC to its path, or build with `--features shaderc`"
        ))
    });
    if !result.status.success() {
        fail(&format!(
            "shader compilation failed: {}\n{}",
            source.display(),
            String::from_utf8_lossy(&result.stderr)
        ));
    }
}

#[cfg(feature = "shaderc")]
fn compile(source: &Path, output: &Path, extra: &[&str]) {
    let text =
        std::fs::read_to_string(source).unwrap_or_else(|e| fail(&format!("{}: {e}", source.display())));
    let kind = match source.extension().and_then(|e| e.to_str()) {
        Some("vert") => shaderc::ShaderKind::Vertex,
        _ => shaderc::ShaderKind::Fragment,
    };
    let compiler = shaderc::Compiler::new().unwrap_or_else(|e| fail(&format!("shaderc: {e}")));
    let mut options = shaderc::CompileOptions::new().unwrap_or_else(|e| fail(&format!("shaderc: {e}")));
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_0 as u32);
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    options.set_warnings_as_errors();
    for (name, value) in defines::SHADER_DEFINES {
        options.add_macro_definition(name, Some(&value.to_string()));
    }
    for name in extra {
        options.add_macro_definition(name, None);
    }
    options.set_include_callback(|name, _, _, _| {
        let path = Path::new("glsl").join(name);
        let content = std::fs::read_to_string(&path).map_err(|e| format!("{name}: {e}"))?;
        Ok(shaderc::ResolvedInclude { resolved_name: path.display().to_string(), content })
    });
    let name = source.display().to_string();
    let artifact = compiler
        .compile_into_spirv(&text, kind, &name, "main", Some(&options))
        .unwrap_or_else(|e| fail(&format!("shader compilation failed: {name}\n{e}")));
    std::fs::write(output, artifact.as_binary_u8())
        .unwrap_or_else(|e| fail(&format!("{}: {e}", output.display())));
}
