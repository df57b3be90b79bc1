//! The `clip` command-line tool and the facade, tested from outside: one module per area.
//!
//! One test binary per crate: each file beside this one is a module of it, so a release
//! test build links one binary instead of one per file (see the README's build figures).

mod bad_input;
mod calibrate_cli;
mod common;
mod demo_cli;
mod denoise_cli;
mod denoise_signals;
mod determinism;
mod interrupted_writes;
mod launcher_cli;
mod lift_cli;
mod nlos_cli;
mod output_folder_cli;
mod oversized_cli;
mod readme_commands;
mod stability;
mod tof_cli;
mod transform_sizes;
mod usage_errors;
mod user_operator;
mod verify_cli;
