//! RenderDoc frame captures (`render --capture-frame N`): a clear error when the process was
//! not launched under RenderDoc or the frame is not one of those rendered, and (ignored unless
//! asked for: it needs RenderDoc's `renderdoccmd`) a real capture on the machine's driver.

use std::process::Command;

mod common;

use common::{run, yamidama};

#[test]
fn capture_without_renderdoc_says_to_launch_under_it() {
    let tmp = common::TempDir::new("capture-none");
    let dir = tmp.0.clone();
    let (code, out, err) =
        run(yamidama().current_dir(&dir).args(["render", "--size", "16x16", "--capture-frame", "1"]));
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(err.contains("RenderDoc is not attached"), "{err}");
    assert!(err.contains("renderdoccmd capture yamidama"), "the message says how to launch: {err}");
    assert!(!err.contains("panicked"), "{err}");
    // It fails before rendering anything.
    assert!(!dir.join("out/render.png").exists());
}

#[test]
fn capture_of_a_frame_not_rendered_is_refused() {
    for (frames, n) in [("2", "3"), ("1", "0")] {
        let (code, _, err) =
            run(yamidama().args(["render", "--size", "16x16", "--frames", frames, "--capture-frame", n]));
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(&format!("--capture-frame {n}")) && err.contains("frames count from 1"), "{err}");
        assert!(err.contains(&format!("{frames} frame(s) are rendered")), "{err}");
    }
}

#[test]
fn help_says_frames_count_from_one() {
    let (code, out, _) = run(yamidama().args(["render", "--help"]));
    assert_eq!(code, 0);
    assert!(out.contains("--capture-frame <N>") && out.contains("1 = the first"), "{out}");
}

/// Under RenderDoc: frame 2 of 3 is captured and its file reported. Needs `renderdoccmd`
/// (Debian: `apt install renderdoccmd librenderdoc`): `cargo test --test capture -- --ignored`.
#[test]
#[ignore = "needs RenderDoc's renderdoccmd on PATH"]
fn capture_under_renderdoc_writes_a_capture_file() {
    let tmp = common::TempDir::new("capture-real");
    let dir = tmp.0.clone();
    let template = dir.join("yamidama");
    let o = Command::new("renderdoccmd")
        .args(["capture", "-w", "-c"])
        .arg(&template)
        .arg(env!("CARGO_BIN_EXE_yamidama"))
        .args(["render", "--size", "64x36", "--frames", "3", "--capture-frame", "2", "--set", "validation=on"])
        .arg("--out")
        .arg(dir.join("frame.png"))
        .env("YAMIDAMA_REQUIRE_VALIDATION", "1")
        .output()
        .expect("run renderdoccmd (is RenderDoc installed?)");
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    let line = out.lines().find(|l| l.starts_with("RenderDoc captured frame 2: "));
    let path = line.map(|l| std::path::PathBuf::from(l.trim_start_matches("RenderDoc captured frame 2: ")));
    let path = path.unwrap_or_else(|| panic!("no capture reported:\n{out}\n{err}"));
    assert!(path.starts_with(&dir), "the capture follows -c: {}", path.display());
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    assert!(size > 1024, "{} is {size} bytes", path.display());
    assert!(!err.contains("validation:"), "validation messages: {err}");
}
