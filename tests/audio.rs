//! Sound without a sound card: the baked files load, a missing or corrupt file is reported by
//! name and stays silent, and the mixer keeps running on its clock.

use std::time::Duration;

use yamidama::audio::{load_sounds, Audio, SOUNDS};

fn sounds_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sounds")
}

#[test]
fn every_baked_sound_loads() {
    let (sounds, errors) = load_sounds(&sounds_dir());
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(sounds.len(), SOUNDS.len());
    assert!(sounds.iter().all(|s| s.as_ref().is_some_and(|s| !s.samples.is_empty())));
}

#[test]
fn missing_and_corrupt_files_are_named_and_the_mixer_runs_on_its_clock() {
    let dir = std::env::temp_dir().join(format!("yamidama-sounds-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // Copy all but two; corrupt one of the others.
    for name in SOUNDS.iter().filter(|n| **n != "hit" && **n != "gate") {
        std::fs::copy(sounds_dir().join(format!("{name}.wav")), dir.join(format!("{name}.wav"))).unwrap();
    }
    std::fs::write(dir.join("swing.wav"), b"RIFF\x10\0\0\0WAVEjunkjunk").unwrap();
    let audio = Audio::start(&dir, true);
    assert_eq!(audio.device, None);
    assert_eq!(audio.errors.len(), 3, "{:?}", audio.errors);
    for bad in ["hit.wav", "gate.wav", "swing.wav"] {
        assert!(audio.errors.iter().any(|e| e.contains(bad)), "{bad} not named in {:?}", audio.errors);
    }
    // Playing a missing sound is harmless; the clock advances.
    audio.play("hit", None, glam::Vec3::ZERO, glam::Vec3::X);
    audio.music(Some("music_boss"));
    let before = audio.frames.load(std::sync::atomic::Ordering::Relaxed);
    std::thread::sleep(Duration::from_millis(150));
    let after = audio.frames.load(std::sync::atomic::Ordering::Relaxed);
    assert!(after > before + 2400, "the mixer ran {} frames in 150 ms", after - before);
    drop(audio);
}
