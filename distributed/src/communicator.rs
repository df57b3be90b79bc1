//! [`MpiSession`] (MPI initialised for the life of the value) and [`Communicator`], the
//! collective calls clip's distributed operators and spaces make, written once here.

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use mpi::collective::SystemOperation;
use mpi::datatype::{Partition as MpiPartition, PartitionMut};
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::{Communicator as _, CommunicatorCollectives, Root};
use mpi::{Count, Threading};

use crate::{DistributedError, MpiScalar};

/// MPI, initialised (with `MPI_THREAD_SERIALIZED`: rayon's threads may run inside a rank, and
/// MPI is called from one thread at a time) until this value is dropped, which finalises it.
///
/// Drop every [`Communicator`] and distributed operator before the session: a collective call
/// after `MPI_Finalize` aborts the process.
pub struct MpiSession {
    world: Communicator,
    // Dropped last: finalises MPI.
    _universe: Universe,
}

impl fmt::Debug for MpiSession {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MpiSession")
            .field("world", &self.world)
            .finish()
    }
}

impl MpiSession {
    /// Initialises MPI (once per process; `mpirun -np N` starts `N` processes, and a program
    /// started without `mpirun` is a world of one).
    ///
    /// # Errors
    /// [`DistributedError::Initialisation`] when MPI was initialised before or does not grant
    /// serialised threading.
    pub fn init() -> Result<Self, DistributedError> {
        let (universe, threading) = mpi::initialize_with_threading(Threading::Serialized)
            .ok_or_else(|| {
                DistributedError::Initialisation("MPI was already initialised".to_string())
            })?;
        if matches!(threading, Threading::Single | Threading::Funneled) {
            return Err(DistributedError::Initialisation(format!(
                "the MPI library grants {threading:?} threading, serialised is needed"
            )));
        }
        let world = Communicator::new(universe.world());
        Ok(MpiSession {
            world,
            _universe: universe,
        })
    }

    /// The communicator of every process of the run (`MPI_COMM_WORLD`).
    pub fn world(&self) -> Communicator {
        self.world.clone()
    }
}

/// A handle on an MPI communicator: its rank and size, and the collective calls of the
/// distributed vectors and operators. Cheap to clone (shared). Every collective method must be
/// called by every rank of the communicator, in the same order.
#[derive(Clone)]
pub struct Communicator {
    shared: Arc<Shared>,
}

struct Shared {
    comm: Mutex<SimpleCommunicator>,
    rank: usize,
    size: usize,
    /// Bytes of payload this rank has handed to collective calls (see [`Communicator::bytes_sent`]).
    bytes_sent: AtomicU64,
}

// SAFETY: the communicator handle is only used while its mutex is held, so no two MPI calls run
// at once from this process, and `MpiSession::init` has checked that MPI granted at least
// `MPI_THREAD_SERIALIZED`, under which MPI may be called from any thread provided the calls do
// not overlap. The handle itself is an opaque value that MPI does not tie to a thread.
unsafe impl Send for Shared {}
// SAFETY: as for `Send`: every use of the handle through `&Shared` takes the mutex first.
unsafe impl Sync for Shared {}

impl fmt::Debug for Communicator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Communicator(rank {} of {})", self.rank(), self.size())
    }
}

/// `counts` as MPI's `int` counts with their displacements.
fn counts_and_displacements(
    counts: &[usize],
) -> Result<(Vec<Count>, Vec<Count>), DistributedError> {
    let too_large = |n: usize| DistributedError::TooLarge {
        elements: n,
        limit: Count::MAX as usize,
    };
    let total: usize = counts.iter().sum();
    if total > Count::MAX as usize {
        return Err(too_large(total));
    }
    let c: Vec<Count> = counts.iter().map(|&n| n as Count).collect();
    let d: Vec<Count> = c
        .iter()
        .scan(0, |at, &n| {
            let here = *at;
            *at += n;
            Some(here)
        })
        .collect();
    Ok((c, d))
}

impl Communicator {
    fn new(comm: SimpleCommunicator) -> Self {
        let rank = comm.rank() as usize;
        let size = comm.size() as usize;
        Communicator {
            shared: Arc::new(Shared {
                comm: Mutex::new(comm),
                rank,
                size,
                bytes_sent: AtomicU64::new(0),
            }),
        }
    }

    fn comm(&self) -> MutexGuard<'_, SimpleCommunicator> {
        // A poisoned lock means a panic inside an MPI call of this process; the handle itself
        // holds no state of ours that the panic could have left half-written.
        self.shared
            .comm
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    fn count_bytes<T>(&self, elements: usize) {
        let bytes = (elements * std::mem::size_of::<T>()) as u64;
        self.shared.bytes_sent.fetch_add(bytes, Ordering::Relaxed);
    }

    /// This process's rank, `0 .. size`.
    pub fn rank(&self) -> usize {
        self.shared.rank
    }

    /// The number of processes.
    pub fn size(&self) -> usize {
        self.shared.size
    }

    /// Whether this is rank 0 (the rank that reads whole inputs and writes outputs).
    pub fn is_root(&self) -> bool {
        self.shared.rank == 0
    }

    /// The payload bytes this rank has handed to collective calls so far: the values it
    /// contributes to a sum, gathers or scatters, and (rank 0) broadcasts. What the network carries
    /// depends on MPI's algorithms (a tree reduction sends each value about once per rank and
    /// level); this is the count a model of the traffic starts from.
    pub fn bytes_sent(&self) -> u64 {
        self.shared.bytes_sent.load(Ordering::Relaxed)
    }

    /// Waits until every rank has called it.
    pub fn barrier(&self) {
        self.comm().barrier();
    }

    /// Replaces each partial sum by the sum over ranks, added in rank order from an all-gather of
    /// the partials, so that every rank gets the same bits.
    pub fn sum_f64_in_rank_order(&self, partials: &mut [f64]) {
        let k = partials.len();
        if self.size() == 1 || k == 0 {
            return;
        }
        let mut all = vec![0.0f64; k * self.size()];
        self.count_bytes::<f64>(k);
        self.comm().all_gather_into(&*partials, &mut all[..]);
        for (i, p) in partials.iter_mut().enumerate() {
            *p = (0..self.size())
                .map(|r| all[r * k + i])
                .fold(0.0, |a, b| a + b);
        }
    }

    /// `values = sum over ranks of values` on every rank, bit-identical on all of them: a
    /// reduction to rank 0 then a broadcast from it. `send` (the length of `values`) is work
    /// space.
    ///
    /// # Panics
    /// When `send` is shorter than `values`.
    pub fn sum_vector_into_all<T: MpiScalar>(&self, values: &mut [T], send: &mut [T]) {
        if self.size() == 1 {
            return;
        }
        let send = &mut send[..values.len()];
        send.copy_from_slice(values);
        self.count_bytes::<T>(values.len());
        {
            let comm = self.comm();
            let root = comm.process_at_rank(0);
            if self.is_root() {
                root.reduce_into_root(&*send, values, SystemOperation::sum());
            } else {
                root.reduce_into(&*send, SystemOperation::sum());
            }
        }
        self.broadcast(values);
    }

    /// Copies rank 0's `values` into every rank's.
    pub fn broadcast<T: MpiScalar>(&self, values: &mut [T]) {
        if self.size() == 1 {
            return;
        }
        if self.is_root() {
            self.count_bytes::<T>(values.len());
        }
        self.comm().process_at_rank(0).broadcast_into(values);
    }

    /// Copies rank 0's `value` into every rank's.
    pub fn broadcast_usize(&self, value: usize) -> usize {
        let mut v = [value as u64];
        if self.size() > 1 {
            self.comm().process_at_rank(0).broadcast_into(&mut v[..]);
        }
        v[0] as usize
    }

    /// Every rank's `value`, in rank order.
    pub fn all_gather_usize(&self, value: usize) -> Vec<usize> {
        let mut all = vec![0u64; self.size()];
        self.comm().all_gather_into(&(value as u64), &mut all[..]);
        all.into_iter().map(|v| v as usize).collect()
    }

    /// Rank 0 sends `packed[d_r .. d_r + counts[r]]` to rank `r` (`d_r` the sum of the counts
    /// before `r`), which receives it in `part` (`counts[rank]` elements). `packed` is read on
    /// rank 0 only.
    ///
    /// # Errors
    /// [`DistributedError::Length`] when `part` or (rank 0) `packed` has the wrong length, or the
    /// vector exceeds MPI's counts.
    pub fn scatter_from_root<T: MpiScalar>(
        &self,
        packed: Option<&[T]>,
        counts: &[usize],
        part: &mut [T],
    ) -> Result<(), DistributedError> {
        check_count("scatter: this rank's part", part.len(), counts[self.rank()])?;
        let (c, d) = counts_and_displacements(counts)?;
        let comm = self.comm();
        let root = comm.process_at_rank(0);
        if self.is_root() {
            let packed = packed.ok_or(DistributedError::Length {
                what: "scatter: the whole vector on rank 0",
                expected: counts.iter().sum(),
                got: 0,
            })?;
            check_count(
                "scatter: the whole vector",
                packed.len(),
                counts.iter().sum(),
            )?;
            self.count_bytes::<T>(packed.len());
            let partition = MpiPartition::new(packed, c, &d[..]);
            root.scatter_varcount_into_root(&partition, part);
        } else {
            root.scatter_varcount_into(part);
        }
        Ok(())
    }

    /// Rank `r` sends its `part` (`counts[r]` elements) to rank 0, which receives the parts one
    /// after another in rank order into `packed` (read on rank 0 only).
    ///
    /// # Errors
    /// As [`scatter_from_root`](Self::scatter_from_root).
    pub fn gather_to_root<T: MpiScalar>(
        &self,
        part: &[T],
        counts: &[usize],
        packed: Option<&mut [T]>,
    ) -> Result<(), DistributedError> {
        check_count("gather: this rank's part", part.len(), counts[self.rank()])?;
        let (c, d) = counts_and_displacements(counts)?;
        self.count_bytes::<T>(part.len());
        let comm = self.comm();
        let root = comm.process_at_rank(0);
        if self.is_root() {
            let total = counts.iter().sum();
            let packed = packed.ok_or(DistributedError::Length {
                what: "gather: the whole vector on rank 0",
                expected: total,
                got: 0,
            })?;
            check_count("gather: the whole vector", packed.len(), total)?;
            let mut partition = PartitionMut::new(packed, c, &d[..]);
            root.gather_varcount_into_root(part, &mut partition);
        } else {
            root.gather_varcount_into(part);
        }
        Ok(())
    }
}

fn check_count(what: &'static str, got: usize, expected: usize) -> Result<(), DistributedError> {
    if got == expected {
        Ok(())
    } else {
        Err(DistributedError::Length {
            what,
            expected,
            got,
        })
    }
}
