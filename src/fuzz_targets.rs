//! The bodies of the fuzz targets: one function per parser of untrusted input, taking the raw
//! bytes a fuzzer made. Each runs the real parser and panics only when it panics or when what
//! it accepted breaks an invariant (finite transforms, a replay that reads back the same, ...);
//! a refusal is the right answer to most inputs and returns quietly.
//!
//! They live in the library so that the fuzz crate (`fuzz/`, `make fuzz`, libFuzzer) and the
//! ordinary test suite (`tests/fuzz_regressions.rs`, which replays the seed corpus and every
//! crash found) run the same code. Nothing here is used by the game.
//!
//! The path-based loaders (glTF, scene, settings) get the input written to a file in a folder
//! of their own per thread, in `$YAMIDAMA_FUZZ_DIR`, else `/dev/shm` (memory, not the disk,
//! at thousands of files a second), else the system's temporary folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::game::config::Config;
use crate::game::input::Replay;
use crate::scene::Scene;
use crate::settings::Settings;

/// A folder of this thread's own, removed when the thread ends.
struct ScratchDir(PathBuf);

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

thread_local! {
    static SCRATCH: ScratchDir = ScratchDir(make_scratch_dir());
}

fn make_scratch_dir() -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let base = std::env::var_os("YAMIDAMA_FUZZ_DIR").map(PathBuf::from).unwrap_or_else(|| {
        let shm = Path::new("/dev/shm");
        if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        }
    });
    let dir = base.join(format!("yamidama-fuzz-{}-{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed)));
    // A harness that cannot write its scratch files tests nothing: a bug of the set-up.
    std::fs::create_dir_all(&dir).expect("fuzz scratch folder");
    dir
}

/// Writes `data` as `name` in this thread's scratch folder and returns its path.
fn scratch_file(name: &str, data: &[u8]) -> PathBuf {
    let path = SCRATCH.with(|d| d.0.join(name));
    std::fs::write(&path, data).expect("fuzz scratch file");
    path
}

/// What every loaded scene must hold, however strange the file: indices in range, finite
/// numbers wherever the renderer multiplies them into a frame.
fn check_scene(scene: &Scene, what: &str) {
    for (i, d) in scene.draws.iter().enumerate() {
        assert!(d.mesh < scene.meshes.len(), "{what}: draws[{i}] names mesh {} of {}", d.mesh, scene.meshes.len());
        assert!(d.transform.is_finite(), "{what}: draws[{i}] has a transform that is not finite");
    }
    for (i, m) in scene.meshes.iter().enumerate() {
        let n = m.vertices.len();
        assert!(m.indices.iter().all(|&x| (x as usize) < n), "{what}: meshes[{i}] has an index past its {n} vertices");
        assert!(
            m.vertices.iter().all(|v| v.position.iter().all(|x| x.is_finite())),
            "{what}: meshes[{i}] has a position that is not finite"
        );
    }
    for (i, l) in scene.lights.iter().enumerate() {
        assert!(
            l.position.is_finite() && l.color.is_finite() && l.intensity.is_finite() && l.radius.is_finite(),
            "{what}: lights[{i}] is not finite: {l:?}"
        );
    }
    for &c in &scene.collision_draws {
        assert!(c < scene.draws.len(), "{what}: collision draw {c} of {}", scene.draws.len());
    }
    let sun = &scene.sun;
    assert!(sun.direction.is_finite() && sun.color.is_finite() && sun.ambient.is_finite(), "{what}: sun {sun:?}");
    let cam = &scene.camera;
    assert!(
        cam.position.is_finite() && cam.target.is_finite() && cam.fov_y_degrees.is_finite(),
        "{what}: camera {cam:?}"
    );
}

/// A glTF or GLB file (`assets::gltf_scene::load`); the loader tells them apart by content,
/// the name follows it so that messages read right.
pub fn gltf(data: &[u8]) {
    let name = if data.starts_with(b"glTF") { "model.glb" } else { "model.gltf" };
    let path = scratch_file(name, data);
    if let Ok(scene) = crate::assets::gltf_scene::load(&path) {
        check_scene(&scene, "glTF");
    }
    let _ = crate::assets::gltf_scene::load_clips(&path);
}

/// The model the scene target's files can place: one triangle and one point light, in a
/// `.gltf` whose buffer is a data URI (written here, not copied from anywhere).
const SCENE_MODEL: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
"nodes":[{"mesh":0},{"translation":[0,2,0],"extensions":{"KHR_lights_punctual":{"light":0}}}],
"extensionsUsed":["KHR_lights_punctual"],
"extensions":{"KHR_lights_punctual":{"lights":[{"type":"point","color":[1,0.5,0.2],"intensity":5}]}},
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
"bufferViews":[{"buffer":0,"byteLength":36}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}"#;

/// A scene file (`assets::scene_file::load`). Its `[[model]]`s may name `tri.gltf` (above) or
/// `self.toml` (the scene itself, not a glTF: refused); a file naming anything outside the
/// scratch folder is skipped, so the fuzzer reads no file of the machine's.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if !models_stay_inside(text) {
        return;
    }
    scratch_file("tri.gltf", SCENE_MODEL.as_bytes());
    let path = scratch_file("self.toml", data);
    if let Ok(scene) = crate::assets::scene_file::load(&path) {
        check_scene(&scene, "scene");
        for m in &scene.models {
            assert!(m.placement.is_finite(), "scene: placement of {} is not finite", m.file);
            assert!(m.draws.end <= scene.draws.len() && m.rigs.end <= scene.rigs.len(), "scene: model ranges");
        }
    }
}

/// Whether every `[[model]] file` of a scene text is a bare file name (no folder, no `..`).
/// A text that is not TOML passes: the loader refuses it before it opens anything.
fn models_stay_inside(text: &str) -> bool {
    let Ok(table) = text.parse::<toml::Table>() else { return true };
    let Some(models) = table.get("model") else { return true };
    let Some(models) = models.as_array() else { return true };
    models.iter().all(|m| match m.get("file") {
        Some(toml::Value::String(f)) => !f.is_empty() && !f.starts_with('.') && !f.contains(['/', '\\']),
        _ => true,
    })
}

/// A replay file's text (`game::input::Replay::parse`): one that parses writes itself out
/// (`to_text`) as a text that parses to the same replay.
pub fn replay(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(r) = Replay::parse(text, "fuzz.replay") else { return };
    let written = r.to_text();
    match Replay::parse(&written, "written.replay") {
        Ok(back) => assert_eq!(back, r, "replay: read back differently from\n{written}"),
        Err(e) => panic!("replay: its own text is refused: {e}\n{written}"),
    }
    assert!(r.changes.windows(2).all(|w| w[0].0 < w[1].0), "replay: ticks not increasing");
}

/// The settings file (`game::config::Config::load`, and `load_quiet`, which must agree on
/// whether the file is good): a good one is within its ranges and saves and loads back the
/// same; a bad one gives the defaults.
pub fn settings_file(data: &[u8]) {
    let path = scratch_file("settings.toml", data);
    let (quick, quick_ok) = Config::load_quiet(&path);
    let (config, warning) = Config::load(&path);
    // A bad file is moved aside: clear it so the next input finds a clean folder.
    let _ = std::fs::remove_file(path.with_extension("toml.bad"));
    match warning {
        None => {
            assert!(quick_ok, "settings: load took a file load_quiet refused");
            for (a, k) in &quick.bindings {
                assert_eq!(config.bindings.get(a), Some(k), "settings: the two loads bind {a} differently");
            }
            for v in [config.master_volume, config.music_volume, config.effects_volume] {
                assert!((0.0..=1.0).contains(&v), "settings: volume {v} out of [0, 1]");
            }
            config.save(&path).expect("settings: save into the scratch folder");
            let (back, again) = Config::load(&path);
            assert_eq!(again, None, "settings: its own saved file is refused");
            assert_eq!(back, config, "settings: saved and loaded back differently");
        }
        Some(_) => {
            assert!(!quick_ok, "settings: load_quiet took a file load refused");
            assert_eq!(config, Config::default(), "settings: a bad file did not give the defaults");
        }
    }
}

/// `--set key=value` pairs, one a line (`settings::Settings::from_pairs`): accepted ones
/// leave every number finite and in the range the renderer relies on.
pub fn set_pairs(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let pairs: Vec<&str> = text.lines().collect();
    let Ok(s) = Settings::from_pairs(&pairs) else { return };
    assert!(s.exposure.is_finite() && s.exposure > 0.0, "set: exposure {}", s.exposure);
    assert!(s.sun_intensity.is_finite() && s.sun_intensity >= 0.0, "set: sun_intensity {}", s.sun_intensity);
    if let Some((eye, target)) = s.camera {
        assert!(eye.iter().chain(&target).all(|x| x.is_finite()) && eye != target, "set: camera {eye:?} {target:?}");
    }
    assert!(s.anim_time.is_none_or(|t| t.is_finite() && t >= 0.0), "set: anim_time {:?}", s.anim_time);
    assert!(s.lights.is_none_or(|n| n <= 65_536), "set: lights {:?}", s.lights);
    let b = &s.bloom;
    assert!([b.intensity, b.threshold, b.knee].iter().all(|v| v.is_finite() && *v >= 0.0), "set: bloom");
    assert!((1..=8).contains(&b.levels), "set: bloom_levels {}", b.levels);
    let sh = &s.shadow;
    assert!((512..=4096).contains(&sh.size) && sh.blur_radius <= 16, "set: shadow size/blur");
    assert!(sh.min_variance.is_finite() && sh.min_variance >= 0.0, "set: shadow_min_variance");
    assert!((0.0..1.0).contains(&sh.bleed_reduction), "set: shadow_bleed {}", sh.bleed_reduction);
    assert!(sh.distance.is_finite() && sh.distance > 0.0, "set: shadow_distance {}", sh.distance);
    assert!([8, 16, 32].contains(&s.tile) && s.fxaa <= 2, "set: tile {} fxaa {}", s.tile, s.fxaa);
    assert!((32..=2048).contains(&s.sky_size) && s.sky_size.is_power_of_two(), "set: sky_size {}", s.sky_size);
}

/// A WAV file's bytes (`audio::wav::decode`): a decoded sound has a supported rate, at most
/// one sample per two bytes of the file, every sample finite and in [-1, 1], and encodes
/// and decodes back to as many samples.
pub fn wav(data: &[u8]) {
    let Ok(sound) = crate::audio::wav::decode(data, "fuzz.wav") else { return };
    assert!((8000..=192_000).contains(&sound.rate), "wav: rate {}", sound.rate);
    assert!(sound.samples.len() <= data.len().saturating_sub(44) / 2, "wav: more samples than the file holds");
    assert!(sound.samples.iter().all(|s| s.is_finite() && (-1.0..=1.0).contains(s)), "wav: a sample out of [-1, 1]");
    let back = crate::audio::wav::decode(&crate::audio::wav::encode(sound.rate, &sound.samples), "re.wav")
        .expect("wav: its own encoding is refused");
    assert_eq!(back.samples.len(), sound.samples.len(), "wav: re-encoded to another length");
}

/// A target body: the fuzzer's bytes in, a panic for a finding.
pub type Target = fn(&[u8]);

/// The targets by name, as `fuzz/` and the regression test know them.
pub const TARGETS: [(&str, Target); 6] = [
    ("gltf", gltf),
    ("scene", scene),
    ("replay", replay),
    ("settings", settings_file),
    ("set_pairs", set_pairs),
    ("wav", wav),
];
