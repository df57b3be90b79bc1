//! `apply` and `apply_adjoint` of every composite and transform allocate nothing once scratch is
//! sized: a counting global allocator observes a second application on a one-thread rayon pool.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use num_complex::Complex;
use operators::algebra::*;
use operators::embodiments::*;
use operators::testing::{random_vector, seeded_rng};
use operators::transforms::*;
use operators::{LinearOperator, SharedOperator};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call unchanged to the system allocator; the counter has no effect on memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_of(op: &dyn LinearOperator<Complex<f64>>) -> usize {
    let x: Vec<Complex<f64>> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let y: Vec<Complex<f64>> = random_vector(op.range().len(), &mut seeded_rng(2));
    let mut out = vec![Complex::new(0.0, 0.0); op.range().len()];
    let mut back = vec![Complex::new(0.0, 0.0); op.domain().len()];
    let mut scratch = vec![Complex::new(0.0, 0.0); op.scratch_len()];
    op.apply(&mut out, &x, &mut scratch); // warm-up (rayon, planners)
    op.apply_adjoint(&mut back, &y, &mut scratch);
    let before = ALLOCS.load(Ordering::SeqCst);
    op.apply(&mut out, &x, &mut scratch);
    op.apply_adjoint(&mut back, &y, &mut scratch);
    ALLOCS.load(Ordering::SeqCst) - before
}

#[test]
fn applying_composites_and_transforms_allocates_nothing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        type C = Complex<f64>;
        let shape = [8usize, 12];
        let g: SharedOperator<C> = Arc::new(Gradient::new(shape, Boundary::Neumann).unwrap());
        let k: Vec<C> = random_vector(9, &mut seeded_rng(3));
        let conv: SharedOperator<C> =
            Arc::new(Convolution::new(shape, &k, [3, 3], ConvMode::Same).unwrap());
        let fft: SharedOperator<C> = Arc::new(Fft::all_axes(shape, FftNorm::Unitary).unwrap());
        let wav: SharedOperator<C> =
            Arc::new(WaveletTransform::<C>::new(shape, Wavelet::Db2, 2).unwrap());
        let chain: SharedOperator<C> = Arc::new(
            Compose::new(
                Arc::new(Adjoint::new(g.clone())),
                Arc::new(Compose::new(g.clone(), conv.clone()).unwrap()),
            )
            .unwrap(),
        );
        let ops: Vec<SharedOperator<C>> = vec![
            g.clone(),
            conv.clone(),
            fft.clone(),
            wav.clone(),
            chain,
            Arc::new(Sum::new(vec![fft.clone(), wav.clone(), conv.clone()]).unwrap()),
            Arc::new(BlockDiag::new(vec![fft.clone(), g.clone(), conv.clone()]).unwrap()),
            Arc::new(VStack::new(vec![fft.clone(), wav.clone()]).unwrap()),
            Arc::new(HStack::new(vec![fft.clone(), wav.clone()]).unwrap()),
            Arc::new(Kronecker::new(fft.clone(), Arc::new(Identity::new([3])))),
            Arc::new(Scaled::new(Complex::new(0.0, 2.0), wav)),
            // The embodiments and time-of-flight operators (fast batched paths included).
            Arc::new(LensletArray::measured(9).unwrap()),
            Arc::new(PerTimeBin::new(Arc::new(LensletArray::measured(9).unwrap()), 70).unwrap()),
            Arc::new(PerTimeBin::new(conv.clone(), 5).unwrap()),
            Arc::new(SinglePixel::new(shape, 9, CodeKind::PlusMinusOne, 1, 0).unwrap()),
            Arc::new(HadamardPatterns::first(shape, 20).unwrap()),
            Arc::new(Diffuser::new(shape, &k, [1, 3, 3], [1, 1], [5, 6]).unwrap()),
            Arc::new(
                CameraArray::with_random_codes(shape, [2, 2], [5, 7], 3, CodeKind::ZeroOne, 2)
                    .unwrap(),
            ),
            Arc::new(BilinearShear::new(shape, [0.5, -1.5]).unwrap()),
            Arc::new(FourierShear::new(shape, [0.5, -1.5]).unwrap()),
            Arc::new(
                refocus_model(
                    vec![g.clone(), conv.clone()],
                    &ViewGeometry::linear(2, 0.01, 0.02, 1e-5, 1.0).unwrap(),
                    shape,
                    0.7,
                    ShearKind::Bilinear,
                )
                .unwrap(),
            ),
            Arc::new(TimeGain::range_power([4, 12], 1e-11, 0.0, 2.0).unwrap()),
            Arc::new(TemporalResponse::gaussian([4, 12], 1.0).unwrap()),
            Arc::new(
                TemporalResponse::new([4, 80], &random_vector::<C, _>(60, &mut seeded_rng(5)), 3)
                    .unwrap(),
            ),
            Arc::new(TimeGate::window([4, 12], 2, 9).unwrap()),
            Arc::new(Crop::new(shape, &[1, 2], [3, 4]).unwrap()),
        ];
        for op in ops {
            assert_eq!(
                allocations_of(&*op),
                0,
                "{} allocated inside apply",
                op.name()
            );
        }
    });
}
