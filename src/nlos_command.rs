//! `clip nlos`: reconstruct a hidden scene from an LCT MAT-file, a LIFT wall cube, or a built-in
//! simulated scene (`clip nlos simulate`), writing the volume, its projections, a depth map and
//! report.json into a folder that appears whole or not at all.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};

use crate::cli_values::{at_least, at_least_one, non_negative, positive, seed, variant};
use crate::progress;
use clip::imaging::nlos::{
    reconstruct, time_domain_work, write_nlos_outputs, NlosInput, NlosJob, NlosMethod, NlosRun,
    NlosScenario, NlosSimulator, ScenarioSize, SceneName, VirtualWave, WallKind, MIN_SCENARIO_SIDE,
};
use clip::imaging::run_header::RunHeader;

/// The reconstruction options shared by `clip nlos` and `clip nlos simulate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct MethodOptions {
    /// The reconstruction (default: what the input supports: lct on a confocal scan of a planar
    /// wall, phasor on a LIFT wall cube (about a minute on LetterN), hybrid on a simulated curved
    /// or disconnected wall).
    #[arg(long, value_parser = variant::<NlosMethod>())]
    pub(crate) method: Option<NlosMethod>,
    /// The phasor field's virtual wavelength, metres (default: LIFT's 0.048, or 2.5 wall
    /// spacings on a coarser wall; below 2 spacings it is refused: the wave would alias).
    #[arg(long, value_parser = positive)]
    pub(crate) wavelength: Option<f64>,
    /// Cycles of the virtual wave (default LIFT's 3).
    #[arg(long, value_parser = positive)]
    pub(crate) cycles: Option<f64>,
    /// Voxel of bp, fbp and iterative, metres (default: 2 cm; the built-in grid when simulated).
    #[arg(long, value_parser = positive)]
    pub(crate) voxel: Option<f64>,
    /// Iterations of --method iterative (default 50).
    #[arg(long, value_parser = at_least_one)]
    pub(crate) iters: Option<usize>,
    /// The L1 weight of --method iterative, as a fraction of max |A^T y| (default 0.01).
    #[arg(long, value_parser = non_negative)]
    pub(crate) l1: Option<f64>,
    /// LCT's Wiener SNR (default the published 0.8).
    #[arg(long, value_parser = positive)]
    pub(crate) snr: Option<f64>,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// `clip nlos`.
#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct NlosArgs {
    /// Simulate a built-in scene instead of reading a file.
    #[command(subcommand)]
    pub(crate) simulate: Option<NlosSubcommand>,
    /// An LCT MAT-file (`data_s_u.mat`: rect_data and width), or a LIFT wall cube written by
    /// `clip lift` (its `wall_cube.json` or `wall_cube.npy`).
    #[arg(long, required = true)]
    pub(crate) input: Option<PathBuf>,
    /// Output folder (created; files of the same name replaced).
    #[arg(long, required = true)]
    pub(crate) out: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) options: MethodOptions,
}

impl NlosArgs {
    /// A flag the chosen `--method` would ignore, and the subcommand it was given to.
    pub(crate) fn usage_error(&self) -> Option<(&'static [&'static str], String)> {
        match &self.simulate {
            Some(NlosSubcommand::Simulate(s)) => s
                .options
                .usage_error()
                .map(|e| (&["nlos", "simulate"][..], e)),
            None => self.options.usage_error().map(|e| (&["nlos"][..], e)),
        }
    }
}

/// `clip nlos simulate`.
#[derive(Debug, Clone, Subcommand)]
pub(crate) enum NlosSubcommand {
    /// Simulate a built-in hidden scene behind a built-in wall and reconstruct it.
    Simulate(SimulateArgs),
}

/// The options of `clip nlos simulate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct SimulateArgs {
    /// The hidden scene.
    #[arg(long, default_value_t = SceneName::Letter, value_parser = variant::<SceneName>())]
    pub(crate) scene: SceneName,
    /// The relay wall.
    #[arg(long, default_value_t = WallKind::Planar, value_parser = variant::<WallKind>())]
    pub(crate) wall: WallKind,
    /// Wall points per side (at least 4).
    #[arg(long, default_value_t = 32, value_parser = wall_points)]
    pub(crate) wall_points: usize,
    /// Photons per unit of the brightest clean sample (Poisson noise; 0: noise-free).
    #[arg(long, default_value_t = 1000.0, value_parser = non_negative)]
    pub(crate) photons: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1, value_parser = seed)]
    pub(crate) seed: u64,
    /// How the transient is made: `rendered` from the scene's geometry (independent of every
    /// reconstruction) or `model-matched` through the reconstructions' own transient model.
    #[arg(long, default_value_t = NlosSimulator::Rendered, value_parser = variant::<NlosSimulator>())]
    pub(crate) simulator: NlosSimulator,
    /// Output folder (created; files of the same name replaced).
    #[arg(long)]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) options: MethodOptions,
}

/// `--wall-points`: at least [`MIN_SCENARIO_SIDE`] (a usage error below it, exit status 2).
fn wall_points(s: &str) -> Result<usize, String> {
    at_least(
        s,
        MIN_SCENARIO_SIDE,
        "wall points per side of a built-in scenario",
    )
}

impl MethodOptions {
    /// The first given flag that `method` does not use, with the methods that do.
    fn ignored_by(&self, method: NlosMethod) -> Option<(&'static str, &'static str)> {
        use NlosMethod::{Bp, Fbp, Hybrid, Iterative, Lct, Phasor};
        let phasor = [Phasor, Hybrid].contains(&method);
        let time_domain = [Bp, Fbp, Iterative].contains(&method);
        [
            (
                "--wavelength",
                "phasor and hybrid",
                self.wavelength.is_some() && !phasor,
            ),
            (
                "--cycles",
                "phasor and hybrid",
                self.cycles.is_some() && !phasor,
            ),
            (
                "--voxel",
                "bp, fbp and iterative",
                self.voxel.is_some() && !time_domain,
            ),
            (
                "--iters",
                "iterative",
                self.iters.is_some() && method != Iterative,
            ),
            (
                "--l1",
                "iterative",
                self.l1.is_some() && method != Iterative,
            ),
            ("--snr", "lct", self.snr.is_some() && method != Lct),
        ]
        .into_iter()
        .find(|&(_, _, ignored)| ignored)
        .map(|(flag, users, _)| (flag, users))
    }

    /// A flag the chosen `--method` would ignore: a usage error before anything is read.
    pub(crate) fn usage_error(&self) -> Option<String> {
        let method = self.method?;
        self.ignored_by(method).map(|(flag, users)| {
            format!(
                "{flag} is an option of {users}; --method {} would ignore it",
                method.name()
            )
        })
    }
}

/// The job the options ask for on `input`: the method and wavelength default to what the input
/// supports; a flag the default method would ignore is refused.
fn job(o: &MethodOptions, input: &NlosInput) -> Result<NlosJob> {
    let method = o.method.unwrap_or_else(|| NlosMethod::default_for(input));
    if let Some((flag, users)) = o.ignored_by(method) {
        anyhow::bail!(
            "{flag} is an option of {users}, and this input's default method is {}, which would \
             ignore it; give --method",
            method.name()
        );
    }
    let spacing = input.wall_spacing()?;
    let wavelength = o
        .wavelength
        .unwrap_or_else(|| VirtualWave::default_wavelength_for(spacing));
    let defaults = NlosJob::default();
    Ok(NlosJob {
        method,
        wave: VirtualWave::new(wavelength, o.cycles.unwrap_or(defaults.wave.cycles))?,
        voxel_m: o.voxel,
        iterations: o.iters.unwrap_or(defaults.iterations),
        l1_weight: o.l1.unwrap_or(defaults.l1_weight),
        snr: o.snr.unwrap_or(defaults.snr),
    })
}

/// Runs shorter than this go without a note of their expected time.
const NOTE_ABOVE_SECONDS: f64 = 5.0;

/// For a time-domain method expected to take longer than [`NOTE_ABOVE_SECONDS`], a line that
/// says how long and why (wall points times voxels per pass) before it starts.
fn expected_time_note(input: &NlosInput, job: &NlosJob) -> Result<Option<String>> {
    let Some(work) = time_domain_work(input, job)? else {
        return Ok(None);
    };
    let threads = rayon::current_num_threads();
    let [low, high] = work.expected_seconds(threads);
    if high < NOTE_ABOVE_SECONDS {
        return Ok(None);
    }
    let pairs = (work.wall_points * work.voxels) as f64;
    let norm = if work.norm_passes_at_most > 0 {
        format!(
            ", and up to {:.0} s more while the power iteration estimates ||A|| ({} passes at \
             most)",
            high - low,
            work.norm_passes_at_most
        )
    } else {
        String::new()
    };
    Ok(Some(format!(
        "{}: {} wall points x {} voxels = {pairs:.2e} pairs per pass, {} pass{}: about {low:.0} s \
         on {threads} thread{}{norm} (phasor and hybrid take seconds; a larger --voxel cuts the \
         voxels by its cube)",
        job.method.name(),
        work.wall_points,
        work.voxels,
        work.passes,
        if work.passes == 1 { "" } else { "es" },
        if threads == 1 { "" } else { "s" },
    )))
}

fn run(
    input: &NlosInput,
    o: &MethodOptions,
    header: &RunHeader,
    out: &std::path::Path,
) -> Result<String> {
    let job = job(o, input)?;
    if let Some(note) = expected_time_note(input, &job)? {
        if !o.quiet {
            eprintln!("{note}");
        }
    }
    let spinner = progress::spinner(
        o.quiet,
        format!("reconstructing with {}", job.method.name()),
    );
    let result = reconstruct(input, &job);
    spinner.finish_and_clear();
    let run: NlosRun = result?;
    let dir = write_nlos_outputs(&run, &job, header, out)
        .with_context(|| format!("writing {}", out.display()))?;
    let v = &run.volume;
    let p = v.argmax_position();
    Ok(format!(
        "{}: {} in {:.3} s; volume {} x {} x {} (z, y, x), brightest voxel at ({:.3}, {:.3}, {:.3}) m; wrote {}",
        run.method.name(),
        run.input,
        run.seconds,
        v.grid.dims[0],
        v.grid.dims[1],
        v.grid.dims[2],
        p[0],
        p[1],
        p[2],
        dir.display()
    ))
}

/// Runs `clip nlos` (or `clip nlos simulate`) and returns the summary line.
pub(crate) fn run_nlos(args: &NlosArgs) -> Result<String> {
    match &args.simulate {
        Some(NlosSubcommand::Simulate(s)) => {
            let (scene, wall) = (s.scene, s.wall);
            let size = ScenarioSize {
                wall_side: s.wall_points,
                ..ScenarioSize::default()
            };
            let scenario = NlosScenario::builtin(scene, wall, size)?;
            let photons = (s.photons > 0.0).then_some(s.photons);
            let y = scenario.simulate(s.simulator, photons, s.seed)?;
            run(
                &NlosInput::Simulated(Box::new(scenario), y),
                &s.options,
                &RunHeader::new("clip nlos simulate").with_seed(s.seed),
                &s.out,
            )
        }
        None => {
            let input = args
                .input
                .as_ref()
                .context("--input FILE is required (or use `clip nlos simulate`)")?;
            let out = args.out.as_ref().context("--out DIR is required")?;
            // Every error of the reader names the file already.
            let data = NlosInput::read(input)?;
            run(&data, &args.options, &RunHeader::new("clip nlos"), out)
        }
    }
}
