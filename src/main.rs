//! The `clip` command-line tool.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use clip::denoise_command::{run_denoise, DenoiseArgs};

#[derive(Parser)]
#[command(
    name = "clip",
    version,
    about = "Compact light-field photography and matrix-free inverse problems"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Dot-test every built-in operator at representative sizes and print a table; exits non-zero
    /// if any operator fails.
    Verify {
        /// Use small sizes (fast; what the test suite runs).
        #[arg(long)]
        small: bool,
    },
    /// Denoise an .npy array or a grayscale PNG with TV, wavelet shrinkage or BM3D.
    Denoise(DenoiseArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Denoise(args) => match run_denoise(&args) {
            Ok(summary) => {
                println!("{summary}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
        Command::Verify { small } => match clip::verify::verify_builtin(small) {
            Ok(rows) => {
                print!("{}", clip::verify::format_table(&rows));
                let failed = rows.iter().filter(|r| !r.passed()).count();
                println!("{} operators checked, {} failed", rows.len(), failed);
                if failed == 0 {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::FAILURE
                }
            }
            Err(e) => {
                eprintln!("error: could not build the operator catalogue: {e}");
                ExitCode::from(2)
            }
        },
    }
}
