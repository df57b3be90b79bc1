//! The `clip` command-line tool.

use std::process::ExitCode;

mod calibrate_command;
mod cli_values;
mod demo_command;
mod denoise_command;
#[cfg(test)]
mod every_flag_test;
mod launcher;
mod lift_command;
mod nlos_bench_command;
mod nlos_command;
mod progress;
mod tof_command;
mod tradeoff_command;

use calibrate_command::{run_calibrate, CalibrateArgs};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use clip::operators::catalogue::CatalogueSizes;
use clip::operators::testing::{format_table, verify_builtin};
use demo_command::{run_demo_command, DemoArgs};
use denoise_command::{run_denoise, DenoiseArgs};
use lift_command::{run_lift_command, LiftArgs};
use nlos_bench_command::{run_nlos_bench, NlosBenchArgs};
use nlos_command::{run_nlos, NlosArgs};
use tof_command::{run_tof_lightfield, run_tof_reconstruct, run_tof_simulate, TofCommand};
use tradeoff_command::{run_tradeoff_command, TradeoffArgs};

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
    /// Simulate the 7-lenslet CLIP camera on the built-in scene (a letter T at 2 m, a square at
    /// 1 m and a disc at 0.5 m on black), refocus it over 9 depths from 4 m to 0.44 m, and write
    /// the focal stack, an all-in-focus image, a depth map, PNGs and report.json into --out.
    Demo(DemoArgs),
    /// Reconstruct a measured LIFT streak-camera snapshot: the NLOS wall cube (unwarped to wall
    /// time) or the light-in-flight video, with a JSON sidecar, figures and report.json in --out.
    Lift(LiftArgs),
    /// ToF-CLIP: simulate a snapshot of a built-in scene, or reconstruct one into refocused
    /// bins, all-in-focus, range and depth images and a point cloud.
    #[command(subcommand)]
    Tof(TofCommand),
    /// Calibrate a camera by Zhang's method from checkerboard corners (--corners FILE, or the
    /// built-in synthetic rig): intrinsics, radial distortion, poses and their standard errors,
    /// calibration.json into --out.
    Calibrate(CalibrateArgs),
    /// Non-line-of-sight imaging: reconstruct the hidden volume from an LCT MAT-file or a LIFT
    /// wall cube (--method bp|fbp|lct|fk|phasor|hybrid|iterative), or simulate a built-in scene
    /// (`clip nlos simulate`): volume.npy, MIPs, a depth map and report.json into --out.
    Nlos(NlosArgs),
    /// Benchmarks that write tables and figures.
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Time versus error of solver x prior x iterations x precision (and the adjoint) on two
    /// CLIP problems: writes tradeoff.csv and tradeoff.png into --out.
    Tradeoff(TradeoffArgs),
    /// Time, peak memory and error of every NLOS method (and FISTA through the transient model)
    /// on the built-in scenes with ground truth: nlos_tradeoff.csv and nlos_tradeoff.png into
    /// --out (it runs itself under MALLOC_MMAP_THRESHOLD_=65536, so that each method's peak
    /// memory is its own, not hidden by memory an earlier method freed).
    Nlos(NlosBenchArgs),
}

impl Command {
    /// The output folder the command writes, when it writes one (denoise writes one file).
    fn out_folder(&self) -> Option<&std::path::Path> {
        match self {
            Command::Verify { .. } | Command::Denoise(_) => None,
            Command::Demo(a) => Some(&a.out),
            Command::Lift(a) => Some(&a.out),
            Command::Tof(TofCommand::Simulate(a)) => Some(&a.out),
            Command::Tof(TofCommand::Reconstruct(a)) => Some(&a.out),
            Command::Tof(TofCommand::Lightfield(a)) => Some(&a.out),
            Command::Calibrate(a) => a.out.as_deref(),
            Command::Nlos(a) => match &a.simulate {
                Some(nlos_command::NlosSubcommand::Simulate(s)) => Some(&s.out),
                None => a.out.as_deref(),
            },
            Command::Bench(BenchCommand::Tradeoff(a)) => Some(&a.out),
            Command::Bench(BenchCommand::Nlos(a)) => Some(&a.out),
        }
    }

    /// The command's name as typed (`"lift"`, `"bench tradeoff"`), for messages.
    fn name(&self) -> &'static str {
        match self {
            Command::Verify { .. } => "verify",
            Command::Denoise(_) => "denoise",
            Command::Demo(_) => "demo",
            Command::Lift(_) => "lift",
            Command::Tof(TofCommand::Simulate(_)) => "tof simulate",
            Command::Tof(TofCommand::Reconstruct(_)) => "tof reconstruct",
            Command::Tof(TofCommand::Lightfield(_)) => "tof lightfield",
            Command::Calibrate(_) => "calibrate",
            Command::Nlos(_) => "nlos",
            Command::Bench(BenchCommand::Tradeoff(_)) => "bench tradeoff",
            Command::Bench(BenchCommand::Nlos(_)) => "bench nlos",
        }
    }

    /// Whether the command shares its work over the ranks of an MPI launch (`mpirun -np N`):
    /// `clip lift`, built with the feature `mpi`.
    fn shares_over_ranks(&self) -> bool {
        matches!(self, Command::Lift(_)) && cfg!(feature = "mpi")
    }
}

/// Exit status after SIGINT or SIGTERM (128 + SIGINT, as shells report an interrupted job).
const INTERRUPTED: i32 = 130;

/// Prints a command's summary (success) or its error with its causes (failure).
fn finish(result: anyhow::Result<impl std::fmt::Display>) -> ExitCode {
    match result {
        Ok(summary) => {
            // Empty from the MPI ranks that do not write (`mpirun -np N clip lift`).
            let summary = summary.to_string();
            if !summary.is_empty() {
                println!("{summary}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The whole command tree, as parsed: every flag that takes a value accepts negative numbers
/// (their parsers refuse them with the flag's rule).
fn command_line() -> clap::Command {
    cli_values::accept_negative_numbers(Cli::command())
}

/// The parsed command line; a usage error prints clap's message and exits with status 2.
fn parse_command_line() -> Cli {
    let matches = command_line().get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.format(&mut command_line()).exit())
}

/// Exits with a usage error (status 2, before anything runs, with the usage line of the
/// subcommand `path`) when `problem` says the flags do not go together.
fn refuse_usage(path: &[&str], problem: Option<String>) {
    if let Some(problem) = problem {
        let mut command = command_line();
        command.build();
        for name in path {
            if let Some(sub) = command.find_subcommand(name) {
                command = sub.clone();
            }
        }
        command
            .error(clap::error::ErrorKind::ArgumentConflict, problem)
            .exit();
    }
}

/// Exit statuses: 0 success; 1 a failure at run time (a bad or unwritable file, an operator
/// that fails verification, a size whose memory cannot be had); 2 a usage error (an unknown flag
/// or a flag value outside its range, flags that do not go together: reported before any file is
/// read); 130 interrupted.
fn main() -> ExitCode {
    // On SIGINT/SIGTERM, remove the temporary files and folders of writes in progress, say so on
    // one line (over a progress bar's, on a terminal), then exit.
    if let Err(e) = ctrlc::set_handler(|| {
        clip::imaging::io::remove_pending_temporaries();
        use std::io::IsTerminal;
        let clear = if std::io::stderr().is_terminal() {
            "\r\x1b[2K"
        } else {
            ""
        };
        eprintln!("{clear}interrupted: the unfinished outputs are removed");
        std::process::exit(INTERRUPTED);
    }) {
        eprintln!("warning: no clean-up on interruption: {e}");
    }
    let cli = parse_command_line();
    // Several copies started by mpirun would each run the whole job, unless it is shared.
    if let Err(e) =
        launcher::refuse_duplicate_jobs(cli.command.name(), cli.command.shares_over_ranks())
    {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    // An output folder that cannot be made is reported before any work, naming the user's path.
    if let Some(out) = cli.command.out_folder() {
        if let Err(e) = clip::imaging::io::OutputFolder::check(out) {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    }
    match cli.command {
        Command::Bench(BenchCommand::Tradeoff(args)) => finish(run_tradeoff_command(&args)),
        Command::Bench(BenchCommand::Nlos(args)) => {
            if let Some(code) = nlos_bench_command::rerun_with_fresh_buffers() {
                std::process::exit(code);
            }
            finish(run_nlos_bench(&args))
        }
        Command::Tof(TofCommand::Simulate(args)) => finish(run_tof_simulate(&args)),
        Command::Tof(TofCommand::Lightfield(args)) => finish(run_tof_lightfield(&args)),
        Command::Tof(TofCommand::Reconstruct(args)) => {
            refuse_usage(&["tof", "reconstruct"], args.usage_error());
            finish(run_tof_reconstruct(&args))
        }
        Command::Demo(args) => {
            refuse_usage(&["demo"], args.conflict());
            finish(run_demo_command(&args).map(|r| demo_command::summary(&r, &args.out)))
        }
        Command::Lift(args) => {
            finish(run_lift_command(&args).map(|outcome| lift_command::summary(&outcome, &args)))
        }
        Command::Denoise(args) => {
            refuse_usage(&["denoise"], args.usage_error());
            finish(run_denoise(&args))
        }
        Command::Nlos(args) => {
            if let Some((path, problem)) = args.usage_error() {
                refuse_usage(path, Some(problem));
            }
            finish(run_nlos(&args))
        }
        Command::Calibrate(args) => finish(run_calibrate(&args)),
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
    let spinner = progress::spinner(false, "dot-testing the catalogue in four precisions".into());
    let result = verify_builtin(sizes);
    spinner.finish_and_clear();
    match result {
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
            ExitCode::FAILURE
        }
    }
}
