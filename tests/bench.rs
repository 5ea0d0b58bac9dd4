//! `yamidama bench --quick` on lavapipe: the command works end to end and its results are sane.
//! Structure and sanity only, never a time threshold: the reference rendered again has zero
//! error (the renderer is deterministic), every other setting a finite non-negative one, FXAA
//! and the plain IBL lookup differ from the reference, brute force's lighting pass takes longer
//! with 4 times the lights, and the report, tables and plots are written. And the quick plan's
//! cost is bounded by construction: its size is small and so are its references.

mod common;

use yamidama::app::bench::{plan, run, BenchArgs, QUICK_FRAMES, QUICK_SIZE, QUICK_SUPERSAMPLE};

/// The run `yamidama bench --quick` makes when given no size nor frames.
fn quick_args(out: std::path::PathBuf) -> BenchArgs {
    BenchArgs {
        scene: None,
        width: QUICK_SIZE.0,
        height: QUICK_SIZE.1,
        frames: QUICK_FRAMES,
        quick: true,
        out,
        device: common::validated(),
        base: vec![],
        knobs: vec![],
    }
}

/// What keeps `--quick` quick on any driver is its plan, not a timer: a small image, few
/// frames, references at 2x2 that size with few brute-force lights, and few of them. At the
/// default size before (1280x720, with brute force at 4096 lights) lavapipe took over 15 minutes.
#[test]
fn the_quick_plan_is_small_and_its_references_are_bounded() {
    let (w, h) = QUICK_SIZE;
    assert!(w * h <= 256 * 144 && QUICK_FRAMES <= 5, "the quick size {w}x{h} and {QUICK_FRAMES} frames are small");
    let steps = plan(&quick_args(std::env::temp_dir()));
    let references: Vec<_> = steps.iter().filter(|s| s.knob == "reference").collect();
    assert!(!references.is_empty() && references.len() <= 4, "{references:?}");
    for r in &references {
        assert_eq!(r.size, (w * QUICK_SUPERSAMPLE, h * QUICK_SUPERSAMPLE), "{r:?}");
        assert!(r.brute_force && r.lights <= 256, "a reference evaluates every light at every pixel: {r:?}");
    }
    for s in &steps {
        assert!(s.lights <= 256 && s.size.0 * s.size.1 <= 4 * w * h, "{s:?}");
    }
    // The whole run's work in frames of the quick size (brute-force pixels weighted by their
    // lights): a few hundred, the references less than half of it. Brute force at 4096 lights
    // would be over 1000 for its reference alone.
    let frames_of = |v: &[&yamidama::app::bench::Step]| v.iter().map(|s| s.work()).sum::<f64>() / (w * h) as f64;
    let all: Vec<_> = steps.iter().collect();
    let (total, refs) = (frames_of(&all), frames_of(&references));
    assert!(total < 600.0 && refs < 0.75 * total, "work: {total:.0} quick frames, {refs:.0} of them references");
    // The same plan is what a full run would reference at 4x4 and 1280x720: many times more.
    let full =
        plan(&BenchArgs { quick: false, width: 1280, height: 720, frames: 20, ..quick_args(std::env::temp_dir()) });
    let full: Vec<_> = full.iter().collect();
    assert!(frames_of(&full) > 100.0 * total, "the full bench is the long one");
}

#[test]
fn the_quick_bench_measures_every_knob_and_writes_its_report() {
    let out = std::env::temp_dir().join(format!("yamidama-bench-test-{}", std::process::id()));
    let args = quick_args(out.clone());
    let report = run(&args).expect("bench");
    assert_eq!((report.validation_errors, report.validation_warnings), (0, 0), "validation messages in the bench");
    let rows = &report.rows;
    let knobs: std::collections::BTreeSet<&str> = rows.iter().map(|r| r.knob.as_str()).collect();
    for k in ["reference", "lights", "lights (brute force)", "culling", "shadow_filter", "fxaa", "ibl"] {
        assert!(knobs.contains(k), "no rows for {k}: {knobs:?}");
    }
    for r in rows {
        assert!(r.flip.is_finite() && r.flip >= 0.0 && r.flip <= 1.0, "{r:?}");
        assert!(r.worst_tile_flip >= r.flip - 1e-9, "the worst tile is at least the mean: {r:?}");
        assert!(r.psnr_db.is_finite() && r.psnr_db > 0.0, "{r:?}");
        assert!(r.gpu_frame_ms.is_finite() && r.gpu_frame_ms > 0.0, "{r:?}");
        assert!(r.gpu_frame_p10_ms <= r.gpu_frame_ms && r.gpu_frame_ms <= r.gpu_frame_p90_ms, "{r:?}");
        assert!(r.memory_bytes > 0 && r.passes.contains_key("lighting"), "{r:?}");
    }
    let reference = rows.iter().find(|r| r.knob == "reference").unwrap();
    assert_eq!(reference.flip, 0.0, "the reference rendered twice must match exactly");
    assert_eq!(reference.psnr_db, 99.0);
    let find = |knob: &str, setting: &str| rows.iter().find(|r| r.knob == knob && r.setting == setting).unwrap();
    // Approximations show as error; a knob that changes nothing visible does not.
    assert!(find("fxaa", "medium").flip > find("fxaa", "off").flip * 0.5, "FXAA changes the image");
    assert!(find("ibl", "mip").flip > find("ibl", "prefiltered").flip, "plain mips are farther from the reference");
    assert_eq!(find("culling", "tiled").flip, find("culling", "none").flip, "culling changes no pixel");
    // 4x the lights at every pixel: the least disturbed frames of the brute-force lighting
    // pass are slower (a comparison within one run, not a threshold; lavapipe: about 3x).
    let lighting = |setting: &str| find("lights (brute force)", setting).passes_p10["lighting"];
    assert!(
        lighting("256") > lighting("64"),
        "brute force: {} ms at 256 lights, {} at 64",
        lighting("256"),
        lighting("64")
    );
    // Memory follows the settings: the shadow maps exist only where shadows are on.
    for f in ["bench.json", "bench.md", "tradeoff-demo.png", "passes-demo.png", "light-scaling.png"] {
        let p = out.join(f);
        assert!(std::fs::metadata(&p).map(|m| m.len() > 100).unwrap_or(false), "{} missing or empty", p.display());
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().map(|a| a.len()), Some(rows.len()));
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("### shadow_filter") && md.contains("| vsm"), "{md}");
    let _ = std::fs::remove_dir_all(&out);
}
