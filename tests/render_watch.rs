//! `yamidama render --watch` (lavapipe, validation on): the still frame is written again after
//! a shader in the watched folder is saved, and a broken save leaves the file as it was, with
//! the error printed. The binary runs as a user runs it; its output lines are the interface.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

/// The watcher prints a line per round; a minute without one is a failure.
const WAIT: Duration = Duration::from_secs(120);

struct Watching {
    child: Child,
    lines: Receiver<String>,
}

impl Watching {
    /// The next stdout line containing `text` (panics with what came instead).
    fn expect_line(&self, text: &str) -> String {
        let mut seen = Vec::new();
        loop {
            match self.lines.recv_timeout(WAIT) {
                Ok(line) if line.contains("validation") => panic!("{line}"),
                Ok(line) if line.contains(text) => return line,
                Ok(line) => seen.push(line),
                Err(_) => panic!("no line with '{text}' within {WAIT:?}; got {seen:?}"),
            }
        }
    }
}

impl Drop for Watching {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn render_watch_writes_the_frame_again_after_a_save_and_keeps_it_on_an_error() {
    let tmp = common::TempDir::new("render-watch");
    let dir = tmp.0.join("shaders_glsl");
    common::copy_dir(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders_glsl"), &dir);
    let out = tmp.0.join("frame.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_yamidama"))
        .args(["render", "--watch", "--size", "64x36", "--out"])
        .arg(&out)
        .args(["--set", "validation=on", "--set"])
        .arg(format!("shader_dir={}", dir.display()))
        .stdout(Stdio::piped())
        .spawn()
        .expect("yamidama runs");
    let stdout = child.stdout.take().unwrap();
    let (send, lines) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = send.send(line);
        }
    });
    let w = Watching { child, lines };
    w.expect_line("watching");
    let before = image::open(&out).unwrap().to_rgba8();

    // Every lit pixel a bright green.
    let lighting = dir.join("deferred/lighting.comp");
    let text = std::fs::read_to_string(&lighting).unwrap();
    let painted = text.replacen(
        "imageStore(hdr_out, pixel, vec4(result, 1.0));",
        "imageStore(hdr_out, pixel, vec4(0.0, 4.0, 0.0, 1.0));",
        1,
    );
    assert_ne!(painted, text, "lighting.comp's last store moved: update the test");
    std::fs::write(&lighting, &painted).unwrap();
    let line = w.expect_line("reloaded");
    eprintln!("{line}");
    assert!(line.contains("deferred/lighting.comp") && line.contains("lighting"), "{line}");
    let after = image::open(&out).unwrap().to_rgba8();
    let green = after.pixels().filter(|p| p[1] > 200 && p[0] < 30 && p[2] < 30).count();
    assert!(green * 2 > after.pixels().len(), "{green} of {} pixels are green", after.pixels().len());
    assert_ne!(before, after);

    // A broken include: the old pipelines stay, the file is not written again.
    let tonemap = dir.join("include/tonemap.glsl");
    let mut broken = std::fs::read_to_string(&tonemap).unwrap();
    broken.push_str("\nnot glsl at all\n");
    std::fs::write(&tonemap, broken).unwrap();
    w.expect_line("kept the old pipelines");
    assert_eq!(image::open(&out).unwrap().to_rgba8(), after);

    // Fixed again: the frame is rewritten, with no validation message at any point.
    std::fs::write(&lighting, &text).unwrap();
    std::fs::write(
        &tonemap,
        std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders_glsl/include/tonemap.glsl"),
        )
        .unwrap(),
    )
    .unwrap();
    // The two saves may come as one round or two (a slow machine): wait for both.
    let mut rounds = String::new();
    while !(rounds.contains("post/tonemap.frag") && rounds.contains("deferred/lighting.comp")) {
        rounds += &w.expect_line("reloaded");
    }
    assert_eq!(image::open(&out).unwrap().to_rgba8(), before, "the original shaders draw the original frame");
    std::thread::sleep(Duration::from_millis(200));
    let rest: Vec<String> = w.lines.try_iter().collect();
    assert!(rest.iter().all(|l| !l.contains("validation")), "{rest:?}");
}
