//! The `clip` command-line tool.

use std::process::ExitCode;

mod demo_command;
mod denoise_command;
mod tradeoff_command;

use clap::{Parser, Subcommand};
use clip::operators::catalogue::CatalogueSizes;
use clip::operators::testing::{format_table, verify_builtin};
use demo_command::{run_demo, DemoArgs};
use denoise_command::{run_denoise, DenoiseArgs};
use tradeoff_command::{run_tradeoff, TradeoffArgs};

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
    /// Simulate the 7-lenslet CLIP camera on the built-in two-depth scene, reconstruct a focal
    /// stack and an all-in-focus image, and write PNGs and report.json into --out.
    Demo(DemoArgs),
    /// Benchmarks that write tables and figures.
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Time versus error of solver x prior x iterations x precision (and the adjoint) on two
    /// CLIP problems: writes tradeoff.csv and tradeoff.png into --out.
    Tradeoff(TradeoffArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Bench(BenchCommand::Tradeoff(args)) => match run_tradeoff(&args) {
            Ok(rows) => {
                println!("| problem | solver | prior | precision | iterations | seconds | PSNR dB | rel. error | Pareto |");
                println!("|---|---|---|---|---:|---:|---:|---:|---|");
                for r in &rows {
                    println!(
                        "| {} | {} | {} | {} | {} | {:.4} | {:.2} | {:.4} | {} |",
                        r.problem,
                        r.solver,
                        r.prior,
                        r.precision,
                        r.iterations,
                        r.seconds,
                        r.psnr_db,
                        r.relative_error,
                        if r.pareto { "yes" } else { "" }
                    );
                }
                println!(
                    "wrote {} and {}",
                    args.out.join("tradeoff.csv").display(),
                    args.out.join("tradeoff.png").display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
        Command::Demo(args) => match run_demo(&args) {
            Ok(r) => {
                println!(
                    "all-in-focus PSNR {:.2} dB (relative error {:.4}), adjoint {:.2} dB, compression {:.1}x, {} + {} iterations over {} depths, {:.1} s; wrote {}",
                    r.psnr_db,
                    r.relative_error,
                    r.adjoint_psnr_db,
                    r.compression,
                    r.iterations_warm,
                    r.iterations_cold.map_or(String::from("-"), |c| format!("{c} cold")),
                    r.sweep.len(),
                    r.seconds,
                    args.out.join("report.json").display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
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
        Command::Verify { small } => {
            let sizes = if small {
                CatalogueSizes::small()
            } else {
                CatalogueSizes::representative()
            };
            verify(&sizes)
        }
    }
}

/// `clip verify`: the table of the whole catalogue; non-zero exit when any operator fails.
fn verify(sizes: &CatalogueSizes) -> ExitCode {
    match verify_builtin(sizes) {
        Ok(rows) => {
            print!("{}", format_table(&rows));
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
    }
}
