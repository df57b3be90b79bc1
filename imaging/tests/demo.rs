//! The main job at its default (README) setting, through the library: each object in focus at
//! its own depth and blurred at the others, no ghost, no negative value, the depth map right.
//! These tests print the README's figures (`cargo test --release -p clip-imaging demo --
//! --nocapture`).

use clip_imaging::clip_camera::ClipCamera;
use clip_imaging::demo::{run_demo, DemoJob, DemoRun, RefocusMethod, SWEEP_DIOPTRES};
use clip_imaging::progress::{Silent, Stage};
use clip_imaging::scene::LayeredScene;

/// Gradient energy of `h` over `window`, written out here from the formula (forward
/// differences), independently of `clip_imaging::focal_stack::gradient_energy`.
fn gradient_energy(h: &[f64], n: usize, window: &[bool]) -> f64 {
    let mut g = 0.0;
    for r in 0..n {
        for c in 0..n {
            if !window[r * n + c] {
                continue;
            }
            if c + 1 < n {
                g += (h[r * n + c + 1] - h[r * n + c]).powi(2);
            }
            if r + 1 < n {
                g += (h[(r + 1) * n + c] - h[r * n + c]).powi(2);
            }
        }
    }
    g
}

fn print_figures(run: &DemoRun) {
    let r = &run.report;
    println!(
        "{} refocus, n = {}: all-in-focus PSNR {:.2} dB, adjoint {:.2} dB, layered iterations {}, \
         stack min {:.4}, layers min {:.5}, background max {:.4}, {:.1} s",
        r.refocus_method,
        r.job.size,
        r.psnr_db,
        r.adjoint_psnr_db,
        r.layered_iterations,
        r.stack_min,
        r.layers_min,
        r.background_max,
        r.seconds
    );
    for o in &r.objects {
        println!(
            "  {} at {} m: focus peak {:.2} m, contrast {:.2}, refocused PSNR {:.2} dB, \
             depth map exact {:.1} %, within one step {:.1} %",
            o.name,
            o.depth_m,
            o.focus_peak_m,
            o.focus_contrast,
            o.psnr_refocused_db,
            100.0 * o.depth_map_exact,
            100.0 * o.depth_map_within_one_step
        );
    }
}

#[test]
fn the_main_job_refocuses_each_object_at_its_own_depth_at_the_default_size() {
    let job = DemoJob::default();
    assert_eq!(job.size, 128, "the README's setting");
    assert_eq!(job.refocus, RefocusMethod::Layered);
    let mut stages = Vec::new();
    let run = run_demo(&job, &mut |s: Stage, done: usize, total: usize| {
        stages.push((s, done, total))
    })
    .unwrap();
    print_figures(&run);
    let r = &run.report;
    let n = job.size;
    // Progress: every stage the demo runs, begun at 0 and finished at its total, in order.
    let begun: Vec<Stage> = stages.iter().filter(|s| s.1 == 0).map(|s| s.0).collect();
    assert_eq!(
        begun,
        [
            Stage::Simulate,
            Stage::LayeredSolve,
            Stage::Refocus,
            Stage::Adjoint
        ]
    );
    for s in &begun {
        assert!(stages.iter().any(|u| u.0 == *s && u.1 == u.2 && u.2 > 0));
    }
    let scene = LayeredScene::three_objects(n).unwrap();
    let masks = scene.visible_masks();
    let depths: Vec<f64> = SWEEP_DIOPTRES.iter().map(|d| 1.0 / d).collect();
    assert_eq!(r.objects.len(), 3);
    for ((o, mask), true_depth) in r.objects.iter().zip(&masks).zip([2.0, 1.0, 0.5]) {
        assert_eq!(o.depth_m, true_depth);
        // The focus curve is the gradient energy of the stack in the grown box: recomputed.
        let window = clip_imaging::focal_stack::grown_bounding_box(mask, [n, n], n / 16);
        for (i, h) in run.stack.images.iter().enumerate() {
            let g = gradient_energy(h, n, &window);
            assert!(
                (o.focus_curve[i] - g).abs() <= 1e-9 * g.max(1.0),
                "{}",
                o.name
            );
        }
        // In focus at exactly its own sweep depth (the objects sit on sweep depths) ...
        assert!(
            (o.focus_peak_m - true_depth).abs() < 1e-12,
            "{}: peaks at {} m: {:?}",
            o.name,
            o.focus_peak_m,
            o.focus_curve
        );
        // ... and visibly blurred more than one step away: the peak at least twice the focus
        // measure at any depth more than 0.25 D from it (measured: 3.75, 2.68 and 3.67).
        assert!(
            o.focus_contrast >= 2.0,
            "{}: contrast {}",
            o.name,
            o.focus_contrast
        );
        // The layered depth map labels at least 95 % of its pixels exactly (measured 100 %).
        assert!(
            o.depth_map_exact >= 0.95,
            "{}: {}",
            o.name,
            o.depth_map_exact
        );
        // The refocused image at its depth resembles it (measured 18.4-22.8 dB in its box;
        // black everywhere, the box would score about 6-8 dB).
        assert!(
            o.psnr_refocused_db >= 16.0,
            "{}: {}",
            o.name,
            o.psnr_refocused_db
        );
    }
    // No negative values: PDHG applies h >= 0 as its primal prox, so the layers hold it exactly
    // (as a split term it held only to 3e-4 here, and a ToF cube was 28 % negative), and their
    // shift-and-add does too.
    assert!(r.layers_min >= 0.0, "{}", r.layers_min);
    assert!(run.stack.images.iter().flatten().all(|&v| v >= 0.0));
    assert!(r.stack_min >= 0.0);
    // No ghost: where the scene is black at every depth the stack stays below 5 % of the
    // objects' radiance (measured 0.007; the per-depth sweep of the previous demo put 1.26 there).
    assert!(r.background_max <= 0.05, "ghost: {}", r.background_max);
    // The all-in-focus image beats the adjoint approximation by far (measured 24.0 vs 12.8 dB).
    assert!(r.psnr_db >= 23.0, "{}", r.psnr_db);
    assert!(r.psnr_db >= r.adjoint_psnr_db + 8.0);
    // The solve converged to its tolerance rather than hitting the cap.
    assert!(r.layered_iterations < job.layer_iters);
    assert_eq!(r.sweep.len(), depths.len());
    assert_eq!(r.files.last().map(String::as_str), Some("report.json"));
}

/// The per-depth method at the default size: what the README says of it is printed here. Its
/// defocused objects are data no image at the refocus depth explains; at 18x compression they
/// come out as streaks, so only the near disc, the brightest, peaks at its depth.
#[test]
fn the_per_depth_refocus_at_the_default_size() {
    let job = DemoJob {
        refocus: RefocusMethod::PerDepth,
        ..DemoJob::default()
    };
    let run = run_demo(&job, &mut Silent).unwrap();
    print_figures(&run);
    let r = &run.report;
    let disc = &r.objects[2];
    assert!(
        (disc.focus_peak_m - 0.5).abs() < 1e-12,
        "{:?}",
        disc.focus_curve
    );
    assert!(r.stack_min >= 0.0);
    assert_eq!(
        r.iterations_warm,
        run.stack.iterations.iter().sum::<usize>()
    );
    assert!(r.sweep.iter().all(|d| d.iterations >= 1));
}

/// Shift and add over the views: a layer refocused at its own depth is itself; refocused
/// elsewhere its flux is kept (while it stays in the image) and spread into one copy per view,
/// each 1 / views of it, centred where the views' shears say.
#[test]
fn refocusing_a_layer_is_shift_and_add_over_the_views() {
    let n = 48;
    let camera = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let mut layer = vec![0.0; n * n];
    layer[24 * n + 24] = 1.0;
    let own = camera.refocus_layers(&layer, &[1.0], &[1.0]).unwrap();
    let off = own.images[0]
        .iter()
        .zip(&layer)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        off < 1e-12,
        "refocused at its own depth, the layer moved by {off}"
    );
    let views = camera.geometry.views();
    let other = camera.refocus_layers(&layer, &[1.0], &[0.5]).unwrap();
    let h = &other.images[0];
    let flux: f64 = h.iter().sum();
    assert!((flux - 1.0).abs() < 1e-12, "{flux}");
    // The centroid moves by the mean of the views' shear differences (zero for the demo's
    // symmetric row), and the largest copy holds at most 1 / views (bilinear taps split it).
    let (mut cy, mut cx) = (0.0, 0.0);
    for (p, v) in h.iter().enumerate() {
        cy += v * (p / n) as f64;
        cx += v * (p % n) as f64;
    }
    let mut mean = [0.0; 2];
    for k in 0..views {
        let (a, b) = (
            camera.geometry.shear(k, 1.0).unwrap(),
            camera.geometry.shear(k, 0.5).unwrap(),
        );
        mean[0] += (a[0] - b[0]) / views as f64;
        mean[1] += (a[1] - b[1]) / views as f64;
    }
    assert!((cy - 24.0 - mean[0]).abs() < 1e-9 && (cx - 24.0 - mean[1]).abs() < 1e-9);
    let peak = h.iter().copied().fold(0.0, f64::max);
    assert!(peak <= 1.0 / views as f64 + 1e-12, "{peak}");
    // Bad stacks are refused.
    assert!(camera.refocus_layers(&layer[1..], &[1.0], &[1.0]).is_err());
    assert!(camera.refocus_layers(&layer, &[1.0], &[]).is_err());
}
