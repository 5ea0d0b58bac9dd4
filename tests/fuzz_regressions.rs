//! Every input the fuzzers were seeded with (`fuzz/corpus/<target>/`) and every crash they
//! found (`fuzz/regressions/<target>/`, one file per finding, named after what it broke) run
//! through the same target bodies as `make fuzz` (`yamidama::fuzz_targets`), without a fuzzer:
//! a fixed crash that comes back fails here.

use std::path::{Path, PathBuf};

use yamidama::fuzz_targets::TARGETS;

fn inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != ".gitkeep"))
        .collect();
    files.sort();
    files
}

/// Runs every seed and regression input of `target`; fails naming each input that panics.
fn run(target: &str) {
    let body = TARGETS.iter().find(|(n, _)| *n == target).map(|(_, f)| *f).expect("a target of that name");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let seeds = inputs(&root.join("corpus").join(target));
    assert!(!seeds.is_empty(), "fuzz/corpus/{target} holds no seed");
    let regressions = inputs(&root.join("regressions").join(target));
    let mut failed = Vec::new();
    for file in seeds.iter().chain(&regressions) {
        let data = std::fs::read(file).unwrap();
        if let Err(p) = std::panic::catch_unwind(|| body(&data)) {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            failed.push(format!("{}: {msg}", file.display()));
        }
    }
    assert!(failed.is_empty(), "{target}: inputs that still crash:\n{}", failed.join("\n"));
}

#[test]
fn every_target_has_a_test_here() {
    let here = include_str!("fuzz_regressions.rs");
    for (name, _) in TARGETS {
        assert!(here.contains(&format!("run(\"{name}\")")), "no test runs target {name}");
    }
}

#[test]
fn gltf() {
    run("gltf");
}

#[test]
fn scene() {
    run("scene");
}

#[test]
fn replay() {
    run("replay");
}

#[test]
fn settings() {
    run("settings");
}

#[test]
fn set_pairs() {
    run("set_pairs");
}

#[test]
fn wav() {
    run("wav");
}
