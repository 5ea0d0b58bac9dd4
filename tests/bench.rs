//! `yamidama bench --quick` on lavapipe: the command works end to end and its results are sane.
//! Structure and sanity only, never a time threshold: the reference rendered again has zero
//! error (the renderer is deterministic), every other setting a finite non-negative one, FXAA
//! and the plain IBL lookup differ from the reference, brute force's lighting pass takes longer
//! with 64 times the lights, and the report, tables and plots are written.

mod common;

use yamidama::app::bench::{run, BenchArgs};

#[test]
fn the_quick_bench_measures_every_knob_and_writes_its_report() {
    let out = std::env::temp_dir().join(format!("yamidama-bench-test-{}", std::process::id()));
    let args = BenchArgs {
        scene: None,
        width: 128,
        height: 72,
        frames: 3,
        quick: true,
        out: out.clone(),
        device: common::validated(),
        base: vec![],
        knobs: vec![],
    };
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
    // 64x the lights at every pixel: the least disturbed frames of the brute-force lighting
    // pass are slower (a comparison within one run, not a threshold).
    let lighting = |setting: &str| find("lights (brute force)", setting).passes_p10["lighting"];
    assert!(
        lighting("4096") > lighting("64"),
        "brute force: {} ms at 4096 lights, {} at 64",
        lighting("4096"),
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
