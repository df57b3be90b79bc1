//! `apply` and `apply_adjoint` of every operator of the catalogue (composites, transforms,
//! embodiments) allocate nothing once scratch is sized: a counting global allocator observes a
//! second application on a one-thread rayon pool, counting the allocations of that pool's one
//! worker (where all of the application runs), so that what the test harness allocates meanwhile
//! on its own threads is not counted.

use clip_operators::catalogue::{builtin, builtin_complex, CatalogueSizes};
use clip_operators::testing::{random_vector, seeded_rng, CountingAllocator};
use clip_operators::{LinearOperator, Scalar};
use num_complex::Complex;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator::new();

fn allocations_of<T: Scalar>(op: &dyn LinearOperator<T>) -> usize {
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let y: Vec<T> = random_vector(op.range().len(), &mut seeded_rng(2));
    let mut out = vec![T::zero(); op.range().len()];
    let mut back = vec![T::zero(); op.domain().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    op.apply(&mut out, &x, &mut scratch); // warm-up (rayon, planners)
    op.apply_adjoint(&mut back, &y, &mut scratch);
    let before = ALLOCATOR.count_on_this_thread();
    op.apply(&mut out, &x, &mut scratch);
    op.apply_adjoint(&mut back, &y, &mut scratch);
    ALLOCATOR.count_on_this_thread() - before
}

#[test]
fn applying_every_catalogue_operator_allocates_nothing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        // 72 bins: long enough for the chunked batch kernels of the lenslets, and divisible by the
        // 2^3 of the three-level wavelets.
        let sizes = CatalogueSizes {
            image: [16, 24],
            bins: 72,
        };
        let entries = builtin::<Complex<f64>>(&sizes, 3)
            .into_iter()
            .chain(builtin_complex::<f64>(&sizes));
        let mut checked = 0;
        for entry in entries {
            let op = entry
                .operator
                .unwrap_or_else(|e| panic!("{} refused the sizes: {e}", entry.label));
            assert_eq!(
                allocations_of(&*op),
                0,
                "{} ({}) allocated inside apply",
                entry.label,
                op.name()
            );
            checked += 1;
        }
        assert!(checked >= 50, "only {checked} operators checked");
    });
}

/// The real-only entries, and a 3-D `Fft` large enough for its slab pass (two trailing axes
/// grouped) and its parallel split: neither allocates once scratch is sized.
#[test]
fn real_ffts_and_the_slab_pass_allocate_nothing() {
    use clip_operators::catalogue::builtin_real;
    use clip_operators::transforms::{ConvMode, Convolution, Fft, FftNorm};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let sizes = CatalogueSizes {
            image: [16, 24],
            bins: 72,
        };
        let entries = builtin_real::<f64>(&sizes);
        assert!(!entries.is_empty());
        for entry in entries {
            let op = entry.operator.expect("catalogue sizes are valid");
            assert_eq!(allocations_of(&*op), 0, "{} allocated", entry.label);
        }
        // 2^16 values (above the parallel threshold), trailing 32 x 64 slab of 32 KiB.
        let fft = Fft::<f64>::all_axes([32, 32, 64], FftNorm::Unitary).unwrap();
        assert_eq!(allocations_of(&fft), 0, "3-D Fft allocated");
        // A real convolution runs on the real FFT's half spectrum.
        let kernel: Vec<f64> = (0..15).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let conv = Convolution::new([40, 64], &kernel, [3, 5], ConvMode::Same).unwrap();
        assert_eq!(allocations_of(&conv), 0, "real Convolution allocated");
    });
}

/// The per-thread counter sees this thread's allocations and not another thread's (which the
/// total sees): the reason the tests above read it.
#[test]
fn the_counter_sees_this_threads_allocations_only() {
    use std::hint::black_box;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let (go, done) = (
        Arc::new(AtomicBool::new(false)),
        Arc::new(AtomicBool::new(false)),
    );
    let worker = {
        let (go, done) = (go.clone(), done.clone());
        std::thread::spawn(move || {
            while !go.load(Ordering::SeqCst) {
                std::thread::yield_now();
            }
            for i in 0..100u64 {
                black_box(Box::new(i));
            }
            done.store(true, Ordering::SeqCst);
        })
    };
    let (local, total) = (ALLOCATOR.count_on_this_thread(), ALLOCATOR.count());
    go.store(true, Ordering::SeqCst);
    while !done.load(Ordering::SeqCst) {
        std::thread::yield_now();
    }
    assert_eq!(
        ALLOCATOR.count_on_this_thread(),
        local,
        "another thread's allocations counted"
    );
    assert!(
        ALLOCATOR.count() >= total + 100,
        "the total missed the other thread"
    );
    let here = ALLOCATOR.count_on_this_thread();
    black_box(vec![1u8; 64]);
    assert_eq!(ALLOCATOR.count_on_this_thread(), here + 1);
    worker.join().expect("the worker thread");
}
