//! `cargo bench`: runs `vkshade bench` (defaults: the Stanford bunny at 1920×1080, 10 runs per
//! stage, every mode) with the freshly built binary, passing on every argument but cargo's own
//! `--bench`.

fn main() {
    let exe = env!("CARGO_BIN_EXE_vkshade");
    let args = std::env::args().skip(1).filter(|a| a != "--bench");
    let status = std::process::Command::new(exe).arg("bench").args(args).status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => std::process::exit(s.code().unwrap_or(1)),
        Err(e) => {
            eprintln!("error: cannot run {exe}: {e}");
            std::process::exit(1);
        }
    }
}
