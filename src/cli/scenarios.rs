//! `braidworm scenarios`: the embedded scenarios, listed with their
//! one-line descriptions, and `scenarios show NAME` printing one's TOML
//! (to save and edit: `braidworm scenarios show prototype > my.toml`).
//!
//! Every command that takes a scenario path also takes these names
//! (`braidworm run continuous`; see [`super::run::scenario_text`]).

use super::run::embedded_text;
use braidworm::scenario::EMBEDDED;
use clap::{Args, Subcommand};

/// List the embedded scenarios (NAME and description), or print one's TOML.
///
/// Every command that takes a scenario file also takes one of these names
/// (`braidworm run continuous`); `braidworm scenarios show NAME > my.toml`
/// gives a file to edit.
#[derive(Debug, Args)]
pub struct ScenariosArgs {
    #[command(subcommand)]
    pub command: Option<ScenariosCommand>,
}

/// `braidworm scenarios` subcommands.
#[derive(Debug, Subcommand)]
pub enum ScenariosCommand {
    /// Print the TOML of an embedded scenario to standard output.
    Show {
        /// Its name (`braidworm scenarios` lists them).
        name: String,
    },
}

/// The `description = "..."` of a scenario's TOML (empty if none).
fn description(text: &str) -> String {
    toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| t.get("description")?.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Runs `braidworm scenarios`.
pub fn run(args: ScenariosArgs) -> anyhow::Result<()> {
    match args.command {
        None => {
            let width = EMBEDDED.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
            for (name, text) in EMBEDDED {
                outln!("{name:<width$}  {}", description(text));
            }
        }
        Some(ScenariosCommand::Show { name }) => {
            let text = embedded_text(&name, "not")?;
            super::write_stdout(format_args!("{text}"));
        }
    }
    Ok(())
}
