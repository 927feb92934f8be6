//! Probes which libraries make this system's shaderc link and compile a shader, and tells
//! cargo to link them into every program that depends on this crate (see `src/lib.rs`).
//!
//! vkshade asks the `shaderc` crate to prefer the static `libshaderc_combined.a` where it
//! exists, so the probe tries what the crate will link:
//! - with `libshaderc_combined.a`: alone (a truly combined library: the Vulkan SDK's), else
//!   with the static glslang and SPIRV-Tools archives beside it (Debian, Ubuntu: only those
//!   present, since glslang's archive names differ between releases);
//! - without it, `libshaderc.so` alone (complete: Fedora, Arch), else with shared glslang
//!   and SPIRV-Tools.
//!
//! Debian 12's `libshaderc.so` cannot be completed: its built-in GlslangToSpv does not match
//! the layout of glslang-dev 12.0's classes (linked with the static glslang archives it
//! compiles `void main() {}` and crashes on any real shader), while the static
//! `libshaderc_combined.a` with the same archives works. Hence the probe compiles a real
//! shader, and runs it.
//!
//! Each candidate is linked with the C compiler and run; the first that compiles wins.

use std::path::{Path, PathBuf};
use std::process::Command;

/// glslang's and SPIRV-Tools' static archives, in link order (dependents first), as Debian
/// 12 splits them; newer glslang merged some into `glslang`.
const STATIC_CANDIDATES: [&str; 10] = [
    "SPIRV",
    "glslang",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "HLSL",
    "glslang-default-resource-limits",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

/// Shared libraries that complete an under-linked libshaderc where the distribution ships
/// glslang and SPIRV-Tools shared.
const SHARED_CANDIDATES: [&str; 5] =
    ["SPIRV", "glslang", "glslang-default-resource-limits", "SPIRV-Tools-opt", "SPIRV-Tools"];

const PROBE: &str = r##"
#include <shaderc/shaderc.h>
#include <stdio.h>
#include <string.h>
int main(void) {
    const char *source = "#version 450\nvoid main() { gl_Position = vec4(0.0); }\n";
    shaderc_compiler_t compiler = shaderc_compiler_initialize();
    if (!compiler) return 2;
    shaderc_compilation_result_t result = shaderc_compile_into_spv(
        compiler, source, strlen(source), shaderc_vertex_shader, "probe.vert", "main", NULL);
    int ok = shaderc_result_get_compilation_status(result) == shaderc_compilation_status_success
        && shaderc_result_get_length(result) > 0;
    if (!ok) fprintf(stderr, "%s\n", shaderc_result_get_error_message(result));
    shaderc_result_release(result);
    shaderc_compiler_release(compiler);
    return ok ? 0 : 1;
}
"##;

/// One way to link shaderc: libraries in link order.
struct Candidate {
    description: String,
    /// `(name, static?)`.
    libs: Vec<(&'static str, bool)>,
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let Some(dir) = library_dir() else {
        fail("no libshaderc found (looked in $SHADERC_LIB_DIR and the system library directories)");
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let probe_c = out.join("probe.c");
    std::fs::write(&probe_c, PROBE)
        .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", probe_c.display())));

    let mut tried = Vec::new();
    for candidate in candidates(&dir) {
        match probe(&probe_c, &out, &dir, &candidate) {
            Ok(()) => {
                println!("cargo:rustc-link-search=native={}", dir.display());
                for (lib, is_static) in &candidate.libs {
                    println!("cargo:rustc-link-lib={}={lib}", if *is_static { "static" } else { "dylib" });
                }
                if candidate.libs.iter().any(|(_, is_static)| *is_static) {
                    println!("cargo:rustc-link-lib=dylib=stdc++");
                }
                println!("cargo:rustc-env=SHADERC_LINK_FOUND={}", candidate.description);
                return;
            }
            Err(why) => tried.push(format!("{}: {why}", candidate.description)),
        }
    }
    fail(&format!(
        "libshaderc in {} does not link with any candidate set:\n  {}",
        dir.display(),
        tried.join("\n  ")
    ));
}

/// Where shaderc is: `$SHADERC_LIB_DIR`, else the system directories the `shaderc` crate
/// searches.
fn library_dir() -> Option<PathBuf> {
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let mut dirs: Vec<PathBuf> = std::env::var_os("SHADERC_LIB_DIR").map(PathBuf::from).into_iter().collect();
    dirs.extend(
        [format!("/usr/lib/{arch}-linux-gnu"), "/usr/lib64".into(), "/usr/lib".into()].map(PathBuf::from),
    );
    dirs.into_iter().find(|d| {
        ["libshaderc_combined.a", "libshaderc.so", "libshaderc_shared.so"].iter().any(|f| d.join(f).exists())
    })
}

fn candidates(dir: &Path) -> Vec<Candidate> {
    let exists = |file: String| dir.join(file).exists();
    if exists("libshaderc_combined.a".into()) {
        let statics: Vec<&str> =
            STATIC_CANDIDATES.into_iter().filter(|n| exists(format!("lib{n}.a"))).collect();
        let alone = Candidate {
            description: "static libshaderc_combined".into(),
            libs: vec![("shaderc_combined", true)],
        };
        let mut libs = vec![("shaderc_combined", true)];
        libs.extend(statics.iter().map(|n| (*n, true)));
        let description = format!("static libshaderc_combined + {}", statics.join(", "));
        return vec![alone, Candidate { description, libs }];
    }
    let shaderc = if exists("libshaderc.so".into()) { "shaderc" } else { "shaderc_shared" };
    let shared: Vec<&str> = SHARED_CANDIDATES.into_iter().filter(|n| exists(format!("lib{n}.so"))).collect();
    let alone = Candidate { description: format!("lib{shaderc}.so"), libs: vec![(shaderc, false)] };
    let mut libs = vec![(shaderc, false)];
    libs.extend(shared.iter().map(|n| (*n, false)));
    let description = format!("lib{shaderc}.so + {}", shared.join(", "));
    vec![alone, Candidate { description, libs }]
}

/// Links the probe with the C compiler and runs it.
fn probe(source: &Path, out: &Path, dir: &Path, candidate: &Candidate) -> Result<(), String> {
    let exe = out.join("probe");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let mut cmd = Command::new(&cc);
    cmd.arg(source).arg("-o").arg(&exe).arg(format!("-L{}", dir.display()));
    for (lib, is_static) in &candidate.libs {
        cmd.arg(if *is_static { "-Wl,-Bstatic" } else { "-Wl,-Bdynamic" }).arg(format!("-l{lib}"));
    }
    cmd.args(["-Wl,-Bdynamic", "-lstdc++", "-lm", "-lpthread"]);
    let linked = cmd.output().map_err(|e| format!("cannot run `{cc}`: {e}"))?;
    if !linked.status.success() {
        return Err(first_line(&linked.stderr, "link failed"));
    }
    let ran = Command::new(&exe)
        .env("LD_LIBRARY_PATH", dir)
        .output()
        .map_err(|e| format!("cannot run the probe: {e}"))?;
    if !ran.status.success() {
        return Err(first_line(&ran.stderr, &format!("the probe failed ({})", ran.status)));
    }
    Ok(())
}

fn first_line(bytes: &[u8], otherwise: &str) -> String {
    let text = String::from_utf8_lossy(bytes);
    let line = text.lines().rev().find(|l| l.contains("undefined reference")).or_else(|| text.lines().next());
    line.map_or_else(|| otherwise.to_string(), str::to_string)
}

fn fail(message: &str) -> ! {
    eprintln!(
        "shaderc-link: {message}\n\
         vkshade compiles its shaders with the shaderc crate by default. Install the libraries \
         (Debian/Ubuntu: `apt-get install libshaderc-dev glslang-dev spirv-tools`; Fedora: \
         `dnf install libshaderc-devel`), or build with `--no-default-features` to use the \
         `glslc` program instead."
    );
    std::process::exit(1);
}
