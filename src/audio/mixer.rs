//! The mixer: runs on the audio thread (or on a clock when there is no device), adding the
//! playing voices and the music into the output buffer. Sources are mono at their own rate,
//! read at the output's rate with linear interpolation; each voice has a gain and a pan.

use std::sync::Arc;

use super::wav::Sound;

pub type SoundId = usize;

/// What the game thread tells the mixer.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// A one-shot effect: gain in [0, 1] (distance already applied), pan in [-1, 1].
    Play {
        sound: SoundId,
        gain: f32,
        pan: f32,
    },
    /// Loop this music track (None: silence), cross-fading from the current one.
    Music(Option<SoundId>),
    Volumes {
        master: f32,
        music: f32,
        effects: f32,
    },
}

struct Voice {
    sound: SoundId,
    cursor: f64,
    gain: f32,
    pan: f32,
}

struct Track {
    sound: SoundId,
    cursor: f64,
    /// 0 -> 1 fading in, then 1; fading out tracks go down to 0 and stop.
    level: f32,
    fading_out: bool,
}

pub const MAX_VOICES: usize = 32;
/// Seconds a music cross-fade takes.
const MUSIC_FADE: f32 = 1.5;

pub struct Mixer {
    /// Loaded sounds by id; None for a sound that failed to load (it plays silence).
    sounds: Vec<Option<Arc<Sound>>>,
    voices: Vec<Voice>,
    tracks: Vec<Track>,
    rate: u32,
    master: f32,
    music: f32,
    effects: f32,
    /// Frames mixed so far (the clock, with or without a device).
    pub frames_mixed: u64,
}

fn sample(s: &Sound, cursor: f64) -> f32 {
    let i = cursor.floor() as usize;
    let f = (cursor - cursor.floor()) as f32;
    let a = s.samples.get(i).copied().unwrap_or(0.0);
    let b = s.samples.get(i + 1).copied().unwrap_or(0.0);
    a + (b - a) * f
}

impl Mixer {
    pub fn new(sounds: Vec<Option<Arc<Sound>>>, rate: u32) -> Mixer {
        Mixer {
            sounds,
            voices: Vec::new(),
            tracks: Vec::new(),
            rate: rate.max(1),
            master: 1.0,
            music: 1.0,
            effects: 1.0,
            frames_mixed: 0,
        }
    }

    /// The output's rate (set once the device is known).
    pub fn set_rate(&mut self, rate: u32) {
        self.rate = rate.max(1);
    }

    pub fn voices(&self) -> usize {
        self.voices.len()
    }

    pub fn apply(&mut self, c: Command) {
        let unit = |v: f32| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
        match c {
            Command::Play { sound, gain, pan } => {
                if self.sounds.get(sound).is_some_and(Option::is_some) && gain > 0.0 {
                    if self.voices.len() >= MAX_VOICES {
                        // The quietest voice gives way.
                        if let Some((i, _)) =
                            self.voices.iter().enumerate().min_by(|a, b| a.1.gain.total_cmp(&b.1.gain))
                        {
                            self.voices.swap_remove(i);
                        }
                    }
                    let pan = if pan.is_finite() { pan.clamp(-1.0, 1.0) } else { 0.0 };
                    self.voices.push(Voice { sound, cursor: 0.0, gain: unit(gain), pan });
                }
            }
            Command::Music(track) => {
                if self.tracks.iter().any(|t| !t.fading_out && Some(t.sound) == track) {
                    return;
                }
                for t in &mut self.tracks {
                    t.fading_out = true;
                }
                if let Some(sound) = track.filter(|s| self.sounds.get(*s).is_some_and(Option::is_some)) {
                    self.tracks.push(Track { sound, cursor: 0.0, level: 0.0, fading_out: false });
                }
            }
            Command::Volumes { master, music, effects } => {
                self.master = unit(master);
                self.music = unit(music);
                self.effects = unit(effects);
            }
        }
    }

    /// Fills `out` (interleaved, `channels` per frame) with the mix.
    pub fn mix(&mut self, out: &mut [f32], channels: usize) {
        let channels = channels.max(1);
        out.iter_mut().for_each(|s| *s = 0.0);
        let frames = out.len() / channels;
        let fade_step = 1.0 / (MUSIC_FADE * self.rate as f32);
        for t in &mut self.tracks {
            let Some(s) = self.sounds[t.sound].clone() else { continue };
            if s.samples.is_empty() {
                continue;
            }
            let step = s.rate as f64 / self.rate as f64;
            let len = s.samples.len() as f64;
            for f in 0..frames {
                t.level = if t.fading_out { (t.level - fade_step).max(0.0) } else { (t.level + fade_step).min(1.0) };
                let v = sample(&s, t.cursor) * t.level * self.music * self.master;
                for c in 0..channels {
                    out[f * channels + c] += v;
                }
                t.cursor = (t.cursor + step) % len;
            }
        }
        self.tracks.retain(|t| !(t.fading_out && t.level <= 0.0));
        for v in &mut self.voices {
            let Some(s) = self.sounds[v.sound].clone() else { continue };
            let step = s.rate as f64 / self.rate as f64;
            // Equal-power pan.
            let angle = (v.pan + 1.0) * std::f32::consts::FRAC_PI_4;
            let (l, r) = (angle.cos(), angle.sin());
            let g = v.gain * self.effects * self.master;
            for f in 0..frames {
                if v.cursor >= s.samples.len() as f64 {
                    break;
                }
                let x = sample(&s, v.cursor) * g;
                if channels == 1 {
                    out[f] += x;
                } else {
                    out[f * channels] += x * l;
                    out[f * channels + 1] += x * r;
                }
                v.cursor += step;
            }
        }
        self.voices.retain(|v| self.sounds[v.sound].as_ref().is_some_and(|s| v.cursor < s.samples.len() as f64));
        // A soft limit instead of wrapping or hard clipping when many sounds pile up.
        for s in out.iter_mut() {
            *s = if s.is_finite() { s.tanh() } else { 0.0 };
        }
        self.frames_mixed += frames as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(rate: u32, n: usize) -> Option<Arc<Sound>> {
        Some(Arc::new(Sound { rate, samples: (0..n).map(|i| (i as f32 * 0.3).sin() * 0.5).collect() }))
    }

    #[test]
    fn pan_sends_a_voice_to_one_side_and_voices_end() {
        let mut m = Mixer::new(vec![tone(48000, 480)], 48000);
        m.apply(Command::Play { sound: 0, gain: 1.0, pan: -1.0 });
        let mut out = vec![0.0f32; 2 * 256];
        m.mix(&mut out, 2);
        let (l, r): (f32, f32) = out.chunks(2).fold((0.0, 0.0), |(l, r), f| (l + f[0].abs(), r + f[1].abs()));
        assert!(l > 10.0 && r < 1e-3, "{l} {r}");
        m.mix(&mut out, 2);
        m.mix(&mut out, 2);
        assert_eq!(m.voices(), 0, "a one-shot ends");
    }

    #[test]
    fn missing_sounds_are_silent_and_music_loops_and_fades() {
        let mut m = Mixer::new(vec![None, tone(22050, 2205)], 44100);
        m.apply(Command::Play { sound: 0, gain: 1.0, pan: 0.0 });
        assert_eq!(m.voices(), 0, "a sound that failed to load plays nothing");
        m.apply(Command::Music(Some(1)));
        let mut out = vec![0.0f32; 44100 * 3];
        m.mix(&mut out, 1);
        let late: f32 = out[44100 * 2..].iter().map(|s| s.abs()).sum();
        assert!(late > 1000.0, "still playing after the 0.1 s loop wrapped: {late}");
        assert!(
            out[..100].iter().map(|s| s.abs()).sum::<f32>() < out[88100..88200].iter().map(|s| s.abs()).sum::<f32>()
        );
        m.apply(Command::Music(None));
        m.mix(&mut out, 1);
        m.mix(&mut out, 1);
        assert!(out.iter().all(|s| *s == 0.0), "faded out and stopped");
        m.apply(Command::Volumes { master: f32::NAN, music: 2.0, effects: -1.0 });
        assert_eq!((m.master, m.music, m.effects), (0.0, 1.0, 0.0));
        assert!(out.iter().all(|s| s.is_finite()));
    }
}
