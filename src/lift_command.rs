//! `clip lift`: a measured LIFT streak-camera snapshot to the wall cube (NLOS files) or the
//! light-in-flight video, with its sidecar, figures and a report, in a folder that appears whole
//! or not at all.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::cli_values::{at_least_one, bins, non_negative, positive, variant};
use crate::progress;
use clip::imaging::lift::{
    run_lift, write_lift_outputs, BinSelection, LiftJob, LiftReport, LiftRun, Precision,
    SnapshotKind, WallCubeParams, WallCubeSolver,
};
use clip::imaging::polyphase_resample::FilterDesign;
use clip::operators::embodiments::Projector;

/// The options of `clip lift`.
#[derive(Debug, Clone, Args)]
pub(crate) struct LiftArgs {
    /// The LIFT MAT-file: an NLOS `raw_data_NAME.mat` (image_t and Calib_Res) or a
    /// light-in-flight scene such as `DeSense_Ver_HelicalFiber.mat`.
    #[arg(long)]
    pub(crate) input: PathBuf,
    /// The MAT-file holding `Calib_Res` when the input has none (default:
    /// `PREFIX_Calib_Res.mat` beside the input).
    #[arg(long)]
    pub(crate) calibration: Option<PathBuf>,
    /// The streak-distortion sidecar (schema lift-streak-tform/1; default:
    /// `NAME.streak_tform.json` beside the calibration file).
    #[arg(long)]
    pub(crate) tform: Option<PathBuf>,
    /// Output folder (created; files of the same name replaced).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// The solver.
    #[arg(long, default_value_t = WallCubeSolver::Fista, value_parser = variant::<WallCubeSolver>())]
    pub(crate) solver: WallCubeSolver,
    /// The TV weight of `--solver pdhg-tv` (in the units of lambda, on the [0, 1]-normalised
    /// data).
    #[arg(long, default_value_t = WallCubeSolver::DEFAULT_TV_WEIGHT, value_parser = positive)]
    pub(crate) tv_weight: f64,
    /// Iterations (LIFT: 30).
    #[arg(long, default_value_t = 30, value_parser = at_least_one)]
    pub(crate) iters: usize,
    /// The L1 weight (default: the published 0.1 for NLOS, 0.5 for light in flight).
    #[arg(long, value_parser = non_negative)]
    pub(crate) lambda: Option<f64>,
    /// Precision of the solve.
    #[arg(long, default_value_t = Precision::F32, value_parser = variant::<Precision>())]
    pub(crate) precision: Precision,
    /// Time bins to solve: auto (from the first to the last bin with data), all, or A..B
    /// (0-based, B exclusive).
    #[arg(long, default_value = "auto", value_parser = bins)]
    pub(crate) bins: BinSelection,
    /// Bin width in picoseconds (default: the sidecar's dt_ps; LIFT NLOS 4.6, Circle_Square 10).
    #[arg(long, value_parser = positive)]
    pub(crate) dt_ps: Option<f64>,
    /// The lenslets' discretisation.
    #[arg(long, default_value_t = Projector::Footprint, value_parser = variant::<Projector>())]
    pub(crate) projector: Projector,
    /// The band resampling filter.
    #[arg(long, default_value_t = FilterDesign::Matlab, value_parser = variant::<FilterDesign>())]
    pub(crate) resample_filter: FilterDesign,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// What `clip lift` ran, and whether this process wrote it (rank 0).
pub(crate) struct LiftOutcome {
    run: LiftRun,
    report: LiftReport,
    writer: bool,
}

/// Runs `clip lift`.
pub(crate) fn run_lift_command(args: &LiftArgs) -> Result<LiftOutcome> {
    let mut job = LiftJob::new(&args.input);
    job.calibration = args.calibration.clone();
    job.sidecar = args.tform.clone();
    job.dt_s = args.dt_ps.map(|p| p * 1e-12);
    job.filter = args.resample_filter;
    job.params = WallCubeParams {
        iterations: args.iters,
        lambda: args.lambda,
        precision: args.precision,
        bins: args.bins,
        solver: args.solver.with_tv_weight(args.tv_weight),
        projector: args.projector,
    };
    let ranks = Ranks::start()?;
    // Only the writing rank shows progress.
    let mut bar = progress::StageBar::new(args.quiet || !ranks.writes(), "steps");
    let run = ranks.run(&job, &mut bar);
    drop(bar);
    let run = run?;
    let report = LiftReport::new(&job, &run, ranks.count());
    let written = if ranks.writes() {
        let spinner = progress::spinner(args.quiet, "writing the cube and figures".into());
        let written = write_lift_outputs(&run, &args.out, &report).map(|_| ());
        spinner.finish_and_clear();
        written
    } else {
        Ok(())
    };
    // Every rank learns whether the one writer succeeded, so all exit with its status.
    ranks.agree_on(written.is_ok())?;
    written?;
    Ok(LiftOutcome {
        run,
        report,
        writer: ranks.writes(),
    })
}

/// The processes of a `clip lift` run: this one alone, or (built with the feature `mpi`, started
/// by `mpirun -np N`) the ranks of MPI's world, which share the solve's time bins; rank 0 writes.
struct Ranks {
    #[cfg(feature = "mpi")]
    world: clip::distributed::Communicator,
    // Finalises MPI when the command ends, after every use of `world`.
    #[cfg(feature = "mpi")]
    _session: clip::distributed::MpiSession,
}

impl Ranks {
    #[cfg(not(feature = "mpi"))]
    fn start() -> Result<Self> {
        Ok(Ranks {})
    }

    #[cfg(feature = "mpi")]
    fn start() -> Result<Self> {
        let session = clip::distributed::MpiSession::init()?;
        Ok(Ranks {
            world: session.world(),
            _session: session,
        })
    }

    /// The number of processes.
    fn count(&self) -> usize {
        #[cfg(feature = "mpi")]
        return self.world.size();
        #[cfg(not(feature = "mpi"))]
        1
    }

    /// Whether this process writes the outputs (rank 0).
    fn writes(&self) -> bool {
        #[cfg(feature = "mpi")]
        return self.world.is_root();
        #[cfg(not(feature = "mpi"))]
        true
    }

    /// The run, its bins shared over the ranks when there are several.
    fn run(
        &self,
        job: &LiftJob,
        progress: &mut dyn clip::imaging::progress::Progress,
    ) -> Result<LiftRun, clip::imaging::lift::LiftError> {
        #[cfg(feature = "mpi")]
        if self.count() > 1 {
            let sharing = clip::distributed::MpiBinSharing::new(&self.world);
            return clip::imaging::lift::run_lift_shared(job, &sharing, progress);
        }
        run_lift(job, progress)
    }

    /// Fails on every rank when `ok` is false on rank 0 (the writer).
    fn agree_on(&self, ok: bool) -> Result<()> {
        #[cfg(feature = "mpi")]
        if self.world.broadcast_usize(usize::from(ok)) == 0 && !self.writes() {
            anyhow::bail!("rank 0 could not write the outputs");
        }
        let _ = ok;
        Ok(())
    }
}

/// The lines `clip lift` prints (nothing on the ranks that do not write).
pub(crate) fn summary(outcome: &LiftOutcome, args: &LiftArgs) -> String {
    let LiftOutcome {
        run,
        report,
        writer,
    } = outcome;
    if !writer {
        return String::new();
    }
    let mut s = format!(
        "{}: {} cube {} x {} x {} ({} of {} bins solved), {} {} iterations, objective {:.6e}\n",
        run.name,
        match run.kind {
            SnapshotKind::Nlos => "wall",
            SnapshotKind::LightInFlight => "light-in-flight",
        },
        run.side,
        run.side,
        run.nt,
        report.bins_solved_count,
        run.nt,
        run.iterations,
        args.solver,
        run.objective
    );
    for st in &run.stages {
        s += &format!("  {:<16} {:>8.3} s\n", st.stage, st.seconds);
    }
    s += &format!("  {:<16} {:>8.3} s\n", "total", report.seconds_total);
    if report.ranks > 1 {
        s += &format!("  time bins shared over {} MPI ranks\n", report.ranks);
    }
    s += &format!(
        "wrote {}: {}",
        args.out.display(),
        run.kind.output_files().join(", ")
    );
    s
}
