//! Shared by the integration tests: validated device options and message checks, temporary
//! folders, the glTF files under a folder, and whether the official glTF validator is here.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use yamidama::app::headless::RenderArgs;
use yamidama::app::DeviceOptions;
use yamidama::render::stats::Stats;

/// Validation on (with synchronization validation), and required: a machine without the
/// layer fails the test instead of silently skipping the checks.
pub fn validated() -> DeviceOptions {
    DeviceOptions { validation: true, require_validation: true, ..Default::default() }
}

/// Small frames for lavapipe, with a 512-texel shadow map to match.
pub fn small_render(width: u32, height: u32) -> RenderArgs {
    let mut args = RenderArgs { width, height, frames: 3, device: validated(), ..Default::default() };
    args.settings.shadow.size = 512;
    args
}

pub fn assert_no_validation_messages(stats: &Stats, messages: &[String]) {
    assert!(stats.validation.enabled, "validation must be on in tests");
    assert_eq!(
        (stats.validation.errors, stats.validation.warnings),
        (0, 0),
        "validation messages:\n{}",
        messages.join("\n---\n")
    );
}

/// Tears a context down and asserts the validation layer reported nothing, destruction included.
pub fn assert_context_clean(ctx: yamidama::app::Context) {
    let counters = ctx.counters.clone();
    drop(ctx);
    let c = counters.counts();
    assert_eq!((c.errors, c.warnings), (0, 0), "validation messages:\n{}", counters.messages().join("\n---\n"));
}

/// Half-precision bits (an RG16F or RGBA16F target's texels) as f32.
pub fn f16_to_f32(bits: u16) -> f32 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((bits >> 10) & 0x1f) as i32;
    let frac = (bits & 0x3ff) as f32;
    match exp {
        0 => sign * frac * 2f32.powi(-24),
        31 => {
            if frac == 0.0 {
                sign * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        e => sign * (1.0 + frac / 1024.0) * 2f32.powi(e - 15),
    }
}

/// The shared reference assets (../shared/assets-ref, or YAMIDAMA_ASSETS_REF), canonical.
pub fn assets_ref() -> PathBuf {
    let p = std::env::var_os("YAMIDAMA_ASSETS_REF")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets-ref"));
    assert!(
        p.is_dir(),
        "{} is missing: the tests read the shared reference assets (set YAMIDAMA_ASSETS_REF)",
        p.display()
    );
    std::fs::canonicalize(p).unwrap()
}

/// A folder of its own under the system's temp folder, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// `yamidama-<tag>-<pid>`, emptied first.
    pub fn new(tag: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("yamidama-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }

    pub fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    pub fn gltf(&self, name: &str, v: &serde_json::Value) -> PathBuf {
        self.write(name, &serde_json::to_vec(v).unwrap())
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every .gltf and .glb file under `dir`, in path order.
pub fn gltf_files(dir: &Path, out: &mut Vec<PathBuf>) {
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

/// Whether node and the gltf-validator package (on NODE_PATH) can run. Under `make test`
/// (YAMIDAMA_REQUIRE_GLTF_VALIDATOR) their absence is a failure, not a skip.
pub fn gltf_validator_available() -> bool {
    let node_ok = std::process::Command::new("node").arg("--version").output().is_ok_and(|o| o.status.success());
    let module = std::env::var_os("NODE_PATH")
        .map(PathBuf::from)
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("gltf-validator").is_dir()));
    if !node_ok || !module {
        assert!(
            std::env::var_os("YAMIDAMA_REQUIRE_GLTF_VALIDATOR").is_none(),
            "node and the gltf-validator package on NODE_PATH are required here (make test installs them)"
        );
        eprintln!("skipped: needs node and the gltf-validator package on NODE_PATH (make test installs them)");
        return false;
    }
    true
}

/// Copies a folder and everything under it.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// Whether a window test can run: true with a display; without one, false (skip) when
/// YAMIDAMA_SKIP_WINDOW_TEST asks for it, else a failure that says how to get a display.
pub fn window_test_can_run() -> bool {
    if yamidama::app::window::display_available() {
        return true;
    }
    if std::env::var_os("YAMIDAMA_SKIP_WINDOW_TEST").is_some() {
        eprintln!("skipped on request: no display");
        return false;
    }
    panic!("no display: run under xvfb-run (make test does), or set YAMIDAMA_SKIP_WINDOW_TEST=1");
}

/// The `yamidama` binary under test, validation required.
pub fn yamidama() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_yamidama"));
    c.env("YAMIDAMA_REQUIRE_VALIDATION", "1");
    c
}

/// Runs a command: (exit code, stdout, stderr).
pub fn run(c: &mut std::process::Command) -> (i32, String, String) {
    let o = c.output().expect("run yamidama");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}
