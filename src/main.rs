//! The `vkshade` binary: parse the command line, run it, print any error on one line.

use clap::Parser;

fn main() {
    let cli = vkshade::cli::Cli::parse();
    if let Err(e) = vkshade::cli::run(cli) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
