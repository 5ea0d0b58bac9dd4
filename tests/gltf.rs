//! glTF loading against real third-party files in `../shared/assets-ref/` (read in place,
//! never copied): every sample model loads and renders validation-clean, and the official
//! validator's malformed corpus is refused without a panic or a hang.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use yamidama::app::headless::render_scene;
use yamidama::assets::gltf_scene;

fn assets_ref() -> PathBuf {
    let p = std::env::var_os("YAMIDAMA_ASSETS_REF")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets-ref"));
    assert!(
        p.is_dir(),
        "{} is missing: the tests read the shared reference assets (set YAMIDAMA_ASSETS_REF)",
        p.display()
    );
    p
}

fn gltf_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            gltf_files(&p, out);
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

#[test]
fn every_sample_model_loads_and_renders_validation_clean() {
    let root = assets_ref();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() && !p.file_name().unwrap().to_string_lossy().starts_with('_') {
            gltf_files(&p, &mut files);
        }
    }
    assert!(files.len() >= 30, "only {} sample files found under {}", files.len(), root.display());
    let mut rendered = 0;
    for f in &files {
        // Variants using extensions not supported yet must be refused, naming the extension.
        let unsupported = f.components().find_map(|c| match c.as_os_str().to_str() {
            Some("glTF-Draco") => Some("KHR_draco_mesh_compression"),
            Some("glTF-Quantized") => Some("KHR_mesh_quantization"),
            _ => None,
        });
        match (gltf_scene::load(f), unsupported) {
            (Err(e), Some(ext)) => assert!(e.to_string().contains(ext), "{e}"),
            (Ok(_), Some(ext)) => panic!("{}: {ext} is not supported, the load should be refused", f.display()),
            (Err(e), None) => panic!("{e}"),
            (Ok(scene), None) => {
                let mut args = common::small_render(40, 30);
                args.frames = 1;
                let out = render_scene(&scene, &args, &[]).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
                assert_eq!(
                    (out.stats.validation.errors, out.stats.validation.warnings),
                    (0, 0),
                    "{}:\n{}",
                    f.display(),
                    out.validation_messages.join("\n")
                );
                rendered += 1;
            }
        }
    }
    eprintln!("{rendered} of {} sample files rendered (the rest use Draco or quantization, refused)", files.len());
}

#[test]
fn malformed_corpus_is_refused_cleanly_and_valid_files_load() {
    let corpus = assets_ref().join("_glTF-Validator-tests/base/data");
    let mut files = Vec::new();
    gltf_files(&corpus, &mut files);
    assert!(files.len() >= 200, "corpus has only {} files", files.len());
    let (mut valid_ok, mut invalid_refused) = (0, 0);
    let mut valid_refused = Vec::new();
    let mut invalid_accepted = Vec::new();
    // Files on which the third-party parser panics; the loader turns that into an error.
    let mut parser_crashes = Vec::new();
    for f in &files {
        let report = PathBuf::from(format!("{}.report.json", f.display()));
        let Ok(text) = std::fs::read_to_string(&report) else { continue };
        let report: serde_json::Value = serde_json::from_str(&text).unwrap();
        let expected_errors = report["issues"]["numErrors"].as_u64().unwrap();
        let t0 = Instant::now();
        let result = gltf_scene::load(f);
        // A hang guard, not a timing test: anything near this is a loop gone wrong.
        assert!(t0.elapsed() < Duration::from_secs(10), "{} took {:?}", f.display(), t0.elapsed());
        if let Err(e) = &result {
            assert!(e.to_string().starts_with(&f.display().to_string()), "error does not name the file: {e}");
            if e.to_string().contains("parser crashed") {
                parser_crashes.push(f.strip_prefix(&corpus).unwrap().display().to_string());
            }
        }
        match (expected_errors, result) {
            (0, Ok(_)) => valid_ok += 1,
            (0, Err(e)) => valid_refused.push(e.to_string()),
            (_, Err(_)) => invalid_refused += 1,
            (_, Ok(_)) => invalid_accepted.push(f.strip_prefix(&corpus).unwrap().display().to_string()),
        }
    }
    eprintln!(
        "glTF-Validator corpus: valid {valid_ok} loaded, {} refused; invalid {invalid_refused} refused, {} accepted",
        valid_refused.len(),
        invalid_accepted.len()
    );
    eprintln!("invalid but accepted (checks still to add):\n  {}", invalid_accepted.join("\n  "));
    eprintln!("parser panics caught and reported as errors:\n  {}", parser_crashes.join("\n  "));
    eprintln!("valid but refused (mostly limits of the gltf crate's parser):\n  {}", valid_refused.join("\n  "));
    // Floors, not goals: the content issue is not finished (see the note in
    // src/assets/gltf_scene.rs). A change that loads fewer valid files or refuses fewer invalid
    // ones than this fails; raise the floors as checks are added.
    assert!(valid_ok >= 43, "only {valid_ok} valid files load (was 43)");
    assert!(invalid_refused >= 123, "only {invalid_refused} invalid files refused (was 123)");
}
