//! The `vkshade` binary: parse the command line, run it, print any error on one line.
//! Exit status: 0 success, 1 failure, 2 a malformed command line.

use clap::Parser;

mod app;
use clap::error::ErrorKind;

fn main() {
    let cli = match app::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => e.exit(),
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) => {
            // clap's first line says what is wrong; the rest is a pointer to --help.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid command line");
            eprintln!("{}", vkshade::terminal::line(first));
            std::process::exit(2);
        }
    };
    app::signals::install();
    let flags = app::errors::Flags::of(&cli.command);
    if let Err(e) = app::run(cli) {
        eprintln!("error: {}", vkshade::terminal::line(&app::errors::line(&e, flags)));
        std::process::exit(1);
    }
}
