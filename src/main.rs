//! The `braidworm` command line. See `braidworm --help`.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => {
                // One line: clap's first line names the argument and the problem.
                let rendered = e.render().to_string();
                let first = rendered.lines().next().unwrap_or("error: bad arguments");
                eprintln!("{first} (see --help)");
                return ExitCode::from(2);
            }
        },
    };
    match cli::dispatch(args) {
        Ok(()) => match cli::stdout_error() {
            None => ExitCode::SUCCESS,
            Some(e) => {
                eprintln!("error: writing to standard output: {e}");
                ExitCode::from(1)
            }
        },
        Err(error) => {
            eprintln!("error: {}", cli::error_line(&error));
            ExitCode::from(cli::exit_code(&error))
        }
    }
}
