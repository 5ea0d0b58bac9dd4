//! Sound: a small mixer of our own (`mixer.rs`) fed by the game through a channel, playing on
//! the audio device through `cpal`, or, without a device, running on a clock, silently, so
//! the game behaves the same. Sounds are WAV files in `assets/sounds/` made by the bake
//! (`content/sounds.rs`); one that is missing or corrupt is reported by name and stays
//! silent, and the game goes on.

pub mod mixer;
pub mod wav;

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

use glam::Vec3;

use mixer::{Command, Mixer};

/// Every sound the game plays, by name (the file is `assets/sounds/NAME.wav`).
pub const SOUNDS: &[&str] = &[
    "footstep",
    "swing",
    "boss_swing",
    "hit",
    "roll",
    "potion",
    "pickup",
    "gate",
    "boss_roar",
    "land",
    "death",
    "block",
    "parry",
    "impact",
    "guard_break",
    "sentinel_roar",
    "music_title",
    "music_explore",
    "music_boss",
];

/// The output's rate when there is no device.
const CLOCK_RATE: u32 = 48000;

pub struct Audio {
    tx: Sender<Command>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// Frames mixed so far (grows with or without a device).
    pub frames: Arc<AtomicU64>,
    /// The device's name, or None when running on the clock.
    pub device: Option<String>,
    /// Sounds that could not be loaded, with why.
    pub errors: Vec<String>,
}

/// Loads every sound of `SOUNDS` from `dir`; failures come back as messages and None.
pub fn load_sounds(dir: &Path) -> (Vec<Option<Arc<wav::Sound>>>, Vec<String>) {
    let mut errors = Vec::new();
    let sounds = SOUNDS
        .iter()
        .map(|n| match wav::load(&dir.join(format!("{n}.wav"))) {
            Ok(s) => Some(Arc::new(s)),
            Err(e) => {
                errors.push(e.to_string());
                None
            }
        })
        .collect();
    (sounds, errors)
}

fn id(name: &str) -> Option<usize> {
    SOUNDS.iter().position(|s| *s == name)
}

impl Audio {
    /// Starts the mixer on the default output device; `silent` (or no device) runs it on a
    /// clock instead.
    pub fn start(dir: &Path, silent: bool) -> Audio {
        let (sounds, errors) = load_sounds(dir);
        for e in &errors {
            log::error!("sound: {e} (that sound stays silent)");
        }
        let (tx, rx) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let frames = Arc::new(AtomicU64::new(0));
        let (name_tx, name_rx) = channel();
        let thread = {
            let (stop, frames) = (stop.clone(), frames.clone());
            std::thread::Builder::new()
                .name("audio".into())
                .spawn(move || {
                    let engine = Arc::new(Mutex::new(Engine { mixer: Mixer::new(sounds, CLOCK_RATE), rx, frames }));
                    let device = if silent { None } else { device_output(&engine) };
                    match device {
                        Some((name, _stream)) => {
                            let _ = name_tx.send(Some(name));
                            // The stream plays while this thread holds it.
                            while !stop.load(Ordering::Relaxed) {
                                std::thread::park_timeout(std::time::Duration::from_millis(50));
                            }
                        }
                        None => {
                            let _ = name_tx.send(None);
                            clock_output(&engine, &stop);
                        }
                    }
                })
                .ok()
        };
        let device = name_rx.recv_timeout(std::time::Duration::from_secs(3)).ok().flatten();
        Audio { tx, stop, thread, frames, device, errors }
    }

    fn send(&self, c: Command) {
        let _ = self.tx.send(c);
    }

    /// Plays `name` at `at` heard from `ear` facing with `right` (None: not positional):
    /// quieter with distance, panned by direction.
    pub fn play(&self, name: &str, at: Option<Vec3>, ear: Vec3, right: Vec3) {
        let Some(sound) = id(name) else { return };
        let (gain, pan) = match at {
            None => (1.0, 0.0),
            Some(p) => {
                let d = p - ear;
                let dist = d.length();
                let gain = 1.0 / (1.0 + (dist / 6.0).powi(2));
                let pan = if dist > 1e-3 { d.normalize().dot(right.normalize_or_zero()) * 0.8 } else { 0.0 };
                (gain, pan)
            }
        };
        self.send(Command::Play { sound, gain, pan });
    }

    pub fn music(&self, track: Option<&str>) {
        self.send(Command::Music(track.and_then(id)));
    }

    pub fn volumes(&self, master: f32, music: f32, effects: f32) {
        self.send(Command::Volumes { master, music, effects });
    }
}

impl Drop for Audio {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// The mixer and the game's commands, shared by the device's callback or the clock.
struct Engine {
    mixer: Mixer,
    rx: Receiver<Command>,
    frames: Arc<AtomicU64>,
}

impl Engine {
    fn run(&mut self, out: &mut [f32], channels: usize) {
        while let Ok(c) = self.rx.try_recv() {
            self.mixer.apply(c);
        }
        self.mixer.mix(out, channels);
        self.frames.store(self.mixer.frames_mixed, Ordering::Relaxed);
    }
}

/// The mixer inside a cpal output stream: the device's name and the stream (which plays
/// while it is held); None when there is no device or it refuses.
fn device_output(engine: &Arc<Mutex<Engine>>) -> Option<(String, cpal::Stream)> {
    use cpal::traits::{DeviceTrait, HostTrait, StreamTrait};
    let host = cpal::default_host();
    let device = host.default_output_device()?;
    let supported = device.default_output_config().ok()?;
    if supported.sample_format() != cpal::SampleFormat::F32 {
        log::warn!("audio: the device's format is {:?}, not f32; playing silently", supported.sample_format());
        return None;
    }
    let config: cpal::StreamConfig = supported.into();
    let channels = config.channels as usize;
    if let Ok(mut e) = engine.lock() {
        e.mixer.set_rate(config.sample_rate);
    }
    let shared = engine.clone();
    let stream = device
        .build_output_stream(
            config,
            move |data: &mut [f32], _: &cpal::OutputCallbackInfo| {
                if let Ok(mut e) = shared.lock() {
                    e.run(data, channels);
                }
            },
            |e| log::warn!("audio stream: {e}"),
            None,
        )
        .map_err(|e| log::warn!("audio: cannot open the output stream ({e}); playing silently"))
        .ok()?;
    stream.play().ok()?;
    let name = device.description().map(|d| d.to_string()).unwrap_or_else(|_| "audio device".into());
    Some((name, stream))
}

/// No device: the same mixer, run every 10 ms on a clock into a scratch buffer.
fn clock_output(engine: &Arc<Mutex<Engine>>, stop: &AtomicBool) {
    if let Ok(mut e) = engine.lock() {
        e.mixer.set_rate(CLOCK_RATE);
    }
    let mut buf = vec![0.0f32; (CLOCK_RATE / 100) as usize * 2];
    let start = std::time::Instant::now();
    while !stop.load(Ordering::Relaxed) {
        let due = (start.elapsed().as_secs_f64() * CLOCK_RATE as f64) as u64;
        if let Ok(mut e) = engine.lock() {
            while e.mixer.frames_mixed < due {
                e.run(&mut buf, 2);
            }
        }
        std::thread::park_timeout(std::time::Duration::from_millis(10));
    }
}
