//! [`CountingAllocator`]: a global allocator that counts allocations, for tests that an apply or a
//! solver iteration allocates nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

thread_local! {
    /// Allocations and reallocations made by the current thread (const-initialised and without a
    /// destructor, so reading it inside the allocator allocates nothing).
    static ON_THIS_THREAD: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator with counters of allocations and reallocations, one over all threads and
/// one per thread. Install it in a test binary and read
/// [`count_on_this_thread`](Self::count_on_this_thread) around the code that must not allocate,
/// run on a one-thread rayon pool (so that all its work runs on the calling worker):
///
/// ```ignore
/// use clip_operators::testing::CountingAllocator;
/// #[global_allocator]
/// static ALLOCATOR: CountingAllocator = CountingAllocator::new();
/// let before = ALLOCATOR.count_on_this_thread();
/// op.apply(&mut out, &x, &mut scratch);
/// assert_eq!(ALLOCATOR.count_on_this_thread() - before, 0);
/// ```
///
/// The per-thread count leaves out what other threads allocate meanwhile, such as the test
/// harness reporting another test's result, which [`count`](Self::count) includes.
///
/// (`ignore`: a doc test cannot install a global allocator.)
#[derive(Debug)]
pub struct CountingAllocator {
    allocations: AtomicUsize,
}

impl CountingAllocator {
    /// A counter at zero.
    pub const fn new() -> Self {
        CountingAllocator {
            allocations: AtomicUsize::new(0),
        }
    }

    /// Allocations and reallocations so far, on every thread.
    pub fn count(&self) -> usize {
        self.allocations.load(Ordering::SeqCst)
    }

    /// Allocations and reallocations so far by the calling thread (through any instance).
    pub fn count_on_this_thread(&self) -> usize {
        ON_THIS_THREAD.with(Cell::get)
    }

    /// Counts one allocation on both counters.
    fn note(&self) {
        self.allocations.fetch_add(1, Ordering::SeqCst);
        // `try_with`: during the thread's teardown the slot may be gone; that allocation is then
        // only in the total.
        let _ = ON_THIS_THREAD.try_with(|c| c.set(c.get() + 1));
    }
}

impl Default for CountingAllocator {
    fn default() -> Self {
        Self::new()
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds the
// `GlobalAlloc` contract; the counter touches no memory the allocator hands out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.note();
        // SAFETY: the caller's guarantees on `layout` are passed on as they are.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc`/`realloc` above, that is, from `System`, with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.note();
        // SAFETY: as for `dealloc`; `new_size` is the caller's, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
