//! The `yamidama` binary: help, clear errors for bad input, the no-display fallback and the
//! missing-driver exit code.

mod common;

use common::{run, yamidama};

#[test]
fn every_command_has_help() {
    for args in [&["--help"][..], &["play", "--help"], &["render", "--help"], &["gpus", "--help"]] {
        let (code, out, _) = run(yamidama().args(args));
        assert_eq!(code, 0, "{args:?}");
        assert!(out.contains("Usage"), "{args:?}: {out}");
    }
    let (_, out, _) = run(yamidama().args(["render", "--help"]));
    assert!(out.contains("exposure") && out.contains("--stats-json"), "{out}");
}

#[test]
fn bad_input_gets_a_clear_error() {
    let cases: &[(&[&str], &str)] = &[
        (&["render", "--size", "12"], "expected WIDTHxHEIGHT"),
        (&["render", "--size", "0x10"], "expected WIDTHxHEIGHT"),
        (&["render", "--view", "bogus"], "unknown --view 'bogus'"),
        (&["render", "--set", "nope=1"], "unknown key"),
        (&["render", "--set", "exposure=abc"], "not a number"),
        (&["render", "--scene", "/no/such/scene.toml"], "cannot read scene '/no/such/scene.toml'"),
        (&["render", "--frames", "0"], "--frames must be at least 1"),
    ];
    for (args, want) in cases {
        let (code, _, err) = run(yamidama().args(*args));
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: expected '{want}' in: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn no_driver_is_one_sentence_and_exit_code_2() {
    // Point the loader at a driver manifest that does not exist: no device can be found.
    let (code, _, err) = run(yamidama()
        .args(["render", "--size", "8x8", "--out", "target-test-out/none.png"])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("install a Vulkan driver") && err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn play_without_a_display_renders_headless_and_exits_0() {
    let dir = tempdir();
    let (code, out, err) = run(yamidama()
        .current_dir(&dir)
        .args(["play", "--size", "64x40", "--set", "validation=on", "--stats-json", "stats.json"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY"));
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(err.contains("no display found"), "{err}");
    let png = dir.join("out/play.png");
    assert!(out.contains("out/play.png"), "{out}");
    let img = image::open(&png).expect("the fallback wrote a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (64, 40));
    // play's --stats-json, here the headless frame's.
    let stats: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("stats.json")).unwrap()).unwrap();
    assert!(stats["profile"]["passes"].as_array().is_some_and(|p| !p.is_empty()), "{stats}");
    assert!(!err.contains("validation:"), "validation messages: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_writes_png_and_documented_stats() {
    let dir = tempdir();
    let (code, out, err) = run(yamidama().current_dir(&dir).args([
        "render",
        "--size",
        "40x24",
        "--frames",
        "2",
        "--out",
        "shot.png",
        "--stats-json",
        "stats.json",
        "--set",
        "validation=on",
    ]));
    assert_eq!(code, 0, "{out}\n{err}");
    let stats: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("stats.json")).unwrap()).unwrap();
    for key in ["device", "passes", "validation", "gpu_memory_bytes", "frames", "size"] {
        assert!(stats.get(key).is_some(), "stats.json lacks '{key}': {stats}");
    }
    assert!(stats["device"]["name"].is_string() && stats["device"]["type"].is_string());
    assert_eq!(stats["frames"], 2);
    assert_eq!(stats["size"], serde_json::json!([40, 24]));
    assert_eq!(stats["validation"]["errors"], 0);
    assert_eq!(stats["validation"]["warnings"], 0);
    assert!(stats["passes"].as_array().unwrap().iter().all(|p| p["name"].is_string() && p["gpu_ms"].is_number()));
    assert!(image::open(dir.join("shot.png")).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

fn tempdir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let d =
        std::env::temp_dir().join(format!("yamidama-cli-{}-{}", std::process::id(), N.fetch_add(1, Ordering::Relaxed)));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Replay files and replay options from strangers: refused with the file and line, at once.
#[test]
fn hostile_replays_are_refused_quickly() {
    let dir = tempdir();
    let endless = dir.join("endless.replay");
    std::fs::write(
        &endless,
        format!("yamidama-replay 1\nsim {}\nseed 3\nend 18446744073709551615\n", yamidama::game::input::SIM_VERSION),
    )
    .unwrap();
    let late = dir.join("late.replay");
    std::fs::write(
        &late,
        format!(
            "yamidama-replay 1\nsim {}\n18446744073709551614 0 0 0 0 -\nend 5\n",
            yamidama::game::input::SIM_VERSION
        ),
    )
    .unwrap();
    let endless_name = endless.display().to_string();
    let late_name = late.display().to_string();
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["replay", &endless_name, "--headless"],
            format!("{endless_name}: line 4: end: tick 18446744073709551615 is past the longest replay"),
        ),
        (vec!["replay", &late_name, "--headless"], format!("{late_name}: line 3")),
        (vec!["replay", "/dev/zero", "--headless"], "/dev/zero: not a regular file".into()),
        (vec!["replay", &endless_name, "--headless", "--max-seconds", "1e30"], "--max-seconds".into()),
        (vec!["replay", &endless_name, "--headless", "--screenshot-at", "NaN"], "--screenshot-at".into()),
        (vec!["replay", &endless_name, "--headless", "--extra-soldiers", "100000"], "--extra-soldiers".into()),
        // Stats come from a window's renderer: nothing renders headless or for a screenshot.
        (
            vec!["replay", &endless_name, "--headless", "--stats-json", "s.json"],
            "--stats-json s.json: this replay renders nothing".into(),
        ),
        (
            vec!["replay", &endless_name, "--screenshot-at", "1", "--stats-json", "s.json"],
            "--stats-json s.json: written by a replay in a window, not with --screenshot-at".into(),
        ),
    ];
    for (args, want) in cases {
        let t0 = std::time::Instant::now();
        let (code, _, err) = run(yamidama().args(&args));
        // A hang guard: an end near u64::MAX used to play for ever.
        assert!(t0.elapsed().as_secs_f32() < 30.0, "{args:?} took {:?}", t0.elapsed());
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(&want), "{args:?}: expected '{want}' in: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
