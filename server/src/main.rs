//! `rotometer`: the study server and the offline tools, one binary.

use clap::{Parser, Subcommand};

mod cli;

#[derive(Debug, Parser)]
#[command(
    name = "rotometer",
    version,
    about = "Measure human turning behaviour (rotation bias) from a belt-worn IMU"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Count turns in one recording (offline).
    Analyze(cli::analyze::Args),
    /// Generate a simulated recording with ground truth.
    Simulate(cli::simulate::Args),
    /// Compute a calibration profile from a calibration session.
    Calibrate(cli::calibrate::Args),
    /// Convert any readable recording to canonical CSV.
    Convert(cli::convert::Args),
    /// Print a recording's metadata.
    Info(cli::info::Args),
    /// Validate recordings against a known reference path (the paper's Table 2).
    Validate(cli::validate::Args),
    /// Score the walking segments of an analysis against annotated reference walking bouts.
    EvaluateWalking(cli::evaluate_walking::Args),
    /// Run the study server.
    Serve(cli::serve::Args),
    /// Manage API tokens.
    Token(cli::token::Args),
    /// Copy the database, consistent while the server runs, into a new file.
    Backup(cli::backup::Args),
    /// Exit 0 when a running server answers `GET /healthz` (a container health check).
    Healthcheck(cli::healthcheck::Args),
    /// Measure throughput and memory of the pipeline on a generated 24-hour recording.
    Bench(cli::bench::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(a) => cli::analyze::run(a),
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Convert(a) => cli::convert::run(a),
        Command::Info(a) => cli::info::run(a),
        Command::Validate(a) => cli::validate::run(a),
        Command::EvaluateWalking(a) => cli::evaluate_walking::run(a),
        Command::Serve(a) => cli::serve::run(a),
        Command::Token(a) => cli::token::run(a),
        Command::Backup(a) => cli::backup::run(a),
        Command::Healthcheck(a) => cli::healthcheck::run(a),
        Command::Bench(a) => cli::bench::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
