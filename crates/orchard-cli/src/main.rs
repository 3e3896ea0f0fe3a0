//! `orchard-hand`: the command-line front end of the orchard dexterous-hand toolkit.
//!
//! Thin by design: argument parsing (clap) and output formatting live here, every computation is
//! a library call (`orchard-model`, `orchard-kinematics`, `orchard-contact`, `orchard-grasp`).
//! Exit codes: 0 success, 2 bad input (unreadable file, bad JSON, bad model, bad arguments),
//! 1 internal failure; the error goes to stderr.

use std::process::ExitCode;

use clap::FromArgMatches;

mod commands;
mod error;
mod joint_config;
mod library_arg;
mod model_arg;
mod output;
mod progress;
mod units;

fn main() -> ExitCode {
    let matches = commands::command().get_matches();
    let cli = commands::Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match commands::run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(error::exit_code(&e))
        }
    }
}
