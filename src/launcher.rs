//! What started this process: a shell, or an MPI launcher (`mpirun -np N`, `mpiexec`) that
//! started N copies of it.
//!
//! Only `clip lift`, built with the feature `mpi`, shares its work over the copies (its time bins
//! over the ranks, rank 0 writing). Every other case would run the whole job N times over, each
//! copy writing the same output folder: a waste of N - 1 machines' time at best. Such a start is
//! refused with an error that says why, before any work is done.
//!
//! The launcher is recognised by the variables it sets in each copy's environment:
//! `OMPI_COMM_WORLD_SIZE` / `OMPI_COMM_WORLD_RANK` (Open MPI) and `PMI_SIZE` / `PMI_RANK` (MPICH,
//! Intel MPI and other PMI launchers).

use anyhow::{bail, Result};

/// The number of copies an MPI launcher started and this copy's rank among them, from the
/// launcher's environment variables; `None` when no launcher is recognised (or its variables do
/// not parse as numbers).
pub(crate) fn launched_copies() -> Option<(usize, usize)> {
    copies_from(|name| std::env::var(name).ok())
}

/// [`launched_copies`] on an environment given as a lookup (what the tests call).
fn copies_from(var: impl Fn(&str) -> Option<String>) -> Option<(usize, usize)> {
    [
        ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"),
        ("PMI_SIZE", "PMI_RANK"),
    ]
    .iter()
    .find_map(|(size, rank)| {
        let size = var(size)?.trim().parse::<usize>().ok()?;
        let rank = var(rank)
            .and_then(|r| r.trim().parse::<usize>().ok())
            .unwrap_or(0);
        Some((size, rank))
    })
}

/// Refuses to run `clip <command>` as one of several copies started by an MPI launcher, unless the
/// command shares its work over them (`shares_over_ranks`: `clip lift` built with the feature
/// `mpi`). Only rank 0 words the refusal, so that `mpirun` shows it once; every copy gets the
/// error and exits with status 1.
pub(crate) fn refuse_duplicate_jobs(command: &str, shares_over_ranks: bool) -> Result<()> {
    check_copies(launched_copies(), command, shares_over_ranks)
}

fn check_copies(
    copies: Option<(usize, usize)>,
    command: &str,
    shares_over_ranks: bool,
) -> Result<()> {
    let Some((size, rank)) = copies.filter(|&(size, _)| size > 1) else {
        return Ok(());
    };
    if shares_over_ranks {
        return Ok(());
    }
    if rank != 0 {
        bail!("refused (rank 0 says why)");
    }
    if command == "lift" {
        bail!(
            "started by an MPI launcher as one of {size} processes, but this clip is built \
             without the feature mpi, so every process would run the whole job and write the \
             same folder: build it with `cargo build --release --features mpi` (needs Open MPI; \
             .ci/mpi-setup installs it), or run it without mpirun"
        );
    }
    bail!(
        "started by an MPI launcher as one of {size} processes, but `clip {command}` does not \
         share its work over MPI ranks (only `clip lift` does), so every process would run the \
         whole job and write the same folder: run it without mpirun"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn the_launchers_variables_are_read() {
        assert_eq!(copies_from(env(&[])), None);
        assert_eq!(
            copies_from(env(&[
                ("OMPI_COMM_WORLD_SIZE", "3"),
                ("OMPI_COMM_WORLD_RANK", "2")
            ])),
            Some((3, 2))
        );
        assert_eq!(
            copies_from(env(&[("PMI_SIZE", " 4 "), ("PMI_RANK", "1")])),
            Some((4, 1))
        );
        // A size that does not parse is no launcher; a missing rank is taken as 0.
        assert_eq!(copies_from(env(&[("PMI_SIZE", "four")])), None);
        assert_eq!(
            copies_from(env(&[("OMPI_COMM_WORLD_SIZE", "2")])),
            Some((2, 0))
        );
    }

    #[test]
    fn only_a_command_that_shares_its_work_runs_as_several_copies() {
        // Alone, or one copy of one: always runs.
        assert!(check_copies(None, "demo", false).is_ok());
        assert!(check_copies(Some((1, 0)), "demo", false).is_ok());
        // Several copies: only a command that shares its work.
        assert!(check_copies(Some((2, 0)), "lift", true).is_ok());
        let lift = check_copies(Some((2, 0)), "lift", false).unwrap_err();
        assert!(lift.to_string().contains("--features mpi"), "{lift}");
        let demo = check_copies(Some((3, 0)), "demo", false).unwrap_err();
        assert!(demo.to_string().contains("`clip demo`"), "{demo}");
        assert!(demo.to_string().contains("one of 3 processes"), "{demo}");
        // The other ranks fail too, tersely.
        let other = check_copies(Some((3, 1)), "demo", false).unwrap_err();
        assert!(other.to_string().contains("rank 0 says why"), "{other}");
    }
}
