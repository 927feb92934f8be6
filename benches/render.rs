//! `cargo bench`: the same measurement as `vkshade bench` (defaults: the Stanford bunny at
//! 1920×1080, 10 runs per stage, every mode), with the freshly built binary timed for the
//! whole-command stage.

use clap::Parser;

#[derive(Parser)]
struct Args {
    #[command(flatten)]
    bench: vkshade::bench::BenchArgs,
    /// Passed by `cargo bench`; ignored.
    #[arg(long, hide = true)]
    bench_flag: bool,
}

fn main() {
    // cargo passes `--bench`; keep every other argument for the benchmark.
    let args =
        std::iter::once("bench".to_string()).chain(std::env::args().skip(1).filter(|a| a != "--bench"));
    let args = Args::parse_from(args);
    let exe = std::path::Path::new(env!("CARGO_BIN_EXE_vkshade"));
    if let Err(e) = vkshade::bench::run_with(&args.bench, exe) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
