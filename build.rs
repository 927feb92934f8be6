//! Compiles every `glsl/*.vert` and `glsl/*.frag` to SPIR-V in `$OUT_DIR/<file>.spv`.
//!
//! The compiler is shaderc's: by default the `shaderc` crate linked in (the `shaderc` feature,
//! on by default; `build-support/shaderc-link` makes Debian's libshaderc linkable), else its
//! command-line driver `glslc` (override the path with `GLSLC`): without the feature, when the
//! crate cannot start a compiler, or with `VKSHADE_SHADER_COMPILER=glslc`. Either way a shader
//! error fails the build with the compiler's own `file:line: error` message, and the compiler
//! used is recorded for `vkshade --version`. The constants of `src/shading/defines.rs` are
//! passed as `-D` macros so that Rust stays their only source.

use std::path::{Path, PathBuf};

mod defines {
    #![allow(dead_code)]
    include!("src/shading/defines.rs");
}

fn main() {
    let glsl_dir = Path::new("glsl");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=glsl");
    println!("cargo:rerun-if-changed=src/shading/defines.rs");
    println!("cargo:rerun-if-env-changed=GLSLC");
    println!("cargo:rerun-if-env-changed=VKSHADE_SHADER_COMPILER");
    let compiler = Compiler::pick();
    println!("cargo:rustc-env=VKSHADE_SHADER_COMPILER={}", compiler.describe());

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
        compiler.compile(source, &out_dir.join(format!("{name}.spv")), &[]);
        // A mode's shaders again with the pass outputs compiled in: `-g` the geometry passes,
        // `-t` the term passes, `-gt` both (src/vulkan/shader.rs picks the variant).
        if MODES.contains(&stem.as_ref()) {
            for (suffix, defines) in PASS_VARIANTS {
                compiler.compile(source, &out_dir.join(format!("{stem}{suffix}.{ext}.spv")), defines);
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

/// The GLSL compiler this build uses.
enum Compiler {
    /// The `shaderc` crate, linked into this build script.
    #[cfg(feature = "shaderc")]
    Crate(shaderc::Compiler),
    /// shaderc's `glslc` program.
    Glslc(String),
}

impl Compiler {
    /// The crate where it is built in and starts, else `glslc`.
    fn pick() -> Compiler {
        let glslc = Compiler::Glslc(std::env::var("GLSLC").unwrap_or_else(|_| "glslc".to_string()));
        if std::env::var("VKSHADE_SHADER_COMPILER").is_ok_and(|v| v == "glslc") {
            return glslc;
        }
        #[cfg(feature = "shaderc")]
        match shaderc::Compiler::new() {
            Ok(compiler) => return Compiler::Crate(compiler),
            Err(e) => println!("cargo:warning=the shaderc crate cannot start a compiler ({e}); using glslc"),
        }
        glslc
    }

    /// In words, for `vkshade --version`.
    fn describe(&self) -> String {
        match self {
            #[cfg(feature = "shaderc")]
            Compiler::Crate(_) => format!("the shaderc crate ({})", shaderc_link::LINKED),
            Compiler::Glslc(path) => format!("glslc ({path})"),
        }
    }

    fn compile(&self, source: &Path, output: &Path, extra: &[&str]) {
        match self {
            #[cfg(feature = "shaderc")]
            Compiler::Crate(compiler) => compile_with_crate(compiler, source, output, extra),
            Compiler::Glslc(path) => compile_with_glslc(path, source, output, extra),
        }
    }
}

fn compile_with_glslc(glslc: &str, source: &Path, output: &Path, extra: &[&str]) {
    use std::process::Command;
    let mut cmd = Command::new(glslc);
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
             set GLSLC to its path, or build with the `shaderc` feature (the default) and its libraries"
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
fn compile_with_crate(compiler: &shaderc::Compiler, source: &Path, output: &Path, extra: &[&str]) {
    // The link flags of an under-linked libshaderc come with this crate (see its docs).
    use shaderc_link as _;
    let text =
        std::fs::read_to_string(source).unwrap_or_else(|e| fail(&format!("{}: {e}", source.display())));
    let kind = match source.extension().and_then(|e| e.to_str()) {
        Some("vert") => shaderc::ShaderKind::Vertex,
        _ => shaderc::ShaderKind::Fragment,
    };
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
