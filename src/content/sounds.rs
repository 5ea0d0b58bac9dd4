//! The game's sounds, synthesised: effects from shaped noise and tones, and three music loops
//! (title, exploration, boss) whose tones fit whole cycles into the loop so it never clicks.
//! Deterministic (a seeded generator, no clocks); written as 16-bit mono WAV at 22050 Hz.

use std::f32::consts::TAU;

use crate::audio::wav;

pub const RATE: u32 = 22050;

struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
}

fn buffer(seconds: f32) -> Vec<f32> {
    vec![0.0; (seconds * RATE as f32) as usize]
}

fn t(i: usize) -> f32 {
    i as f32 / RATE as f32
}

/// One-pole low-pass in place (cutoff in Hz, per sample).
fn lowpass(s: &mut [f32], cutoff: impl Fn(usize) -> f32) {
    let mut y = 0.0;
    for (i, x) in s.iter_mut().enumerate() {
        let a = 1.0 - (-TAU * cutoff(i) / RATE as f32).exp();
        y += a * (*x - y);
        *x = y;
    }
}

/// A resonant band-pass (RBJ biquad) whose centre may move.
fn bandpass(s: &mut [f32], centre: impl Fn(usize) -> f32, q: f32) {
    let (mut x1, mut x2, mut y1, mut y2) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for (i, x) in s.iter_mut().enumerate() {
        let w = TAU * centre(i).clamp(20.0, RATE as f32 * 0.45) / RATE as f32;
        let alpha = w.sin() / (2.0 * q);
        let (b0, b2, a0, a1, a2) = (alpha, -alpha, 1.0 + alpha, -2.0 * w.cos(), 1.0 - alpha);
        let y = (b0 * *x + b2 * x2 - a1 * y1 - a2 * y2) / a0;
        x2 = x1;
        x1 = *x;
        y2 = y1;
        y1 = y;
        *x = y;
    }
}

fn normalise(mut s: Vec<f32>, peak: f32) -> Vec<f32> {
    let m = s.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(1e-6);
    s.iter_mut().for_each(|x| *x *= peak / m);
    s
}

fn decay(i: usize, rate: f32) -> f32 {
    (-t(i) * rate).exp()
}

fn noise_burst(seconds: f32, seed: u64, env: impl Fn(usize) -> f32) -> Vec<f32> {
    let mut n = Noise(seed);
    let mut s = buffer(seconds);
    for (i, x) in s.iter_mut().enumerate() {
        *x = n.next() * env(i);
    }
    s
}

fn footstep() -> Vec<f32> {
    let mut s = noise_burst(0.14, 11, |i| decay(i, 45.0));
    lowpass(&mut s, |_| 900.0);
    for (i, x) in s.iter_mut().enumerate() {
        *x += (TAU * 85.0 * t(i)).sin() * decay(i, 35.0) * 0.6;
    }
    normalise(s, 0.5)
}

fn swing(seconds: f32, from: f32, to: f32, seed: u64) -> Vec<f32> {
    let n = seconds * RATE as f32;
    let mut s = noise_burst(seconds, seed, |i| {
        let u = i as f32 / n;
        (u * std::f32::consts::PI).sin().powi(2)
    });
    bandpass(&mut s, |i| from + (to - from) * (i as f32 / n), 2.5);
    normalise(s, 0.7)
}

fn hit() -> Vec<f32> {
    let mut s = noise_burst(0.3, 23, |i| decay(i, 60.0) * 0.8);
    for (i, x) in s.iter_mut().enumerate() {
        let f = 130.0 * (-t(i) * 6.0).exp() + 55.0;
        *x += (TAU * f * t(i)).sin() * decay(i, 14.0);
        for (k, fr) in [1130.0f32, 1710.0, 2290.0].iter().enumerate() {
            *x += (TAU * fr * t(i)).sin() * decay(i, 18.0 + 6.0 * k as f32) * 0.15;
        }
    }
    normalise(s, 0.85)
}

fn roll() -> Vec<f32> {
    let n = 0.45 * RATE as f32;
    let mut s = noise_burst(0.45, 31, |i| ((i as f32 / n) * std::f32::consts::PI).sin());
    lowpass(&mut s, |_| 500.0);
    normalise(s, 0.5)
}

fn potion() -> Vec<f32> {
    let mut s = buffer(0.7);
    for (i, x) in s.iter_mut().enumerate() {
        let g = (t(i) / 0.23).fract();
        let f = 320.0 - 170.0 * g;
        *x = (TAU * f * t(i)).sin() * (g * std::f32::consts::PI).sin() * decay(i, 1.5);
    }
    normalise(s, 0.5)
}

fn pickup() -> Vec<f32> {
    let mut s = buffer(0.6);
    for (i, x) in s.iter_mut().enumerate() {
        let second = if t(i) > 0.09 { (TAU * 1318.5 * t(i)).sin() * (-(t(i) - 0.09) * 6.0).exp() } else { 0.0 };
        *x = (TAU * 880.0 * t(i)).sin() * decay(i, 6.0) + second;
    }
    normalise(s, 0.45)
}

fn gate() -> Vec<f32> {
    let mut s = noise_burst(1.7, 41, |i| (t(i) * 4.0).min(1.0) * (1.7 - t(i)).clamp(0.0, 0.4) * 2.5);
    lowpass(&mut s, |_| 180.0);
    for (i, x) in s.iter_mut().enumerate() {
        let f = 95.0 + 12.0 * (TAU * 3.0 * t(i)).sin();
        let saw = 2.0 * (f * t(i)).fract() - 1.0;
        *x += saw * 0.12 * (TAU * 0.7 * t(i)).sin().abs();
    }
    normalise(s, 0.7)
}

/// A raw voice of `len` seconds: a sawtooth at `pitch(t)` Hz (its phase carried from sample to
/// sample) with noise (seeded `seed`, at `breath`) mixed in, under `envelope(t)`.
fn voice(len: f32, seed: u64, breath: f32, envelope: impl Fn(f32) -> f32, pitch: impl Fn(f32) -> f32) -> Vec<f32> {
    let mut s = buffer(len);
    let mut n = Noise(seed);
    let mut phase = 0.0f32;
    for (i, x) in s.iter_mut().enumerate() {
        let env = envelope(t(i));
        let f = pitch(t(i));
        phase = (phase + f / RATE as f32).fract();
        *x = ((2.0 * phase - 1.0) * 0.8 + n.next() * breath) * env;
    }
    s
}

fn boss_roar() -> Vec<f32> {
    let len = 1.9;
    let mut s = voice(
        len,
        53,
        0.35,
        |t| (t * 5.0).min(1.0) * ((len - t) * 2.0).clamp(0.0, 1.0),
        |t| 72.0 + 9.0 * (TAU * 5.5 * t).sin() + 25.0 * (t / len),
    );
    bandpass(&mut s, |i| 420.0 + 160.0 * (TAU * 1.3 * t(i)).sin(), 1.2);
    normalise(s, 0.9)
}

fn land() -> Vec<f32> {
    let mut s = noise_burst(1.0, 61, |i| decay(i, 7.0));
    lowpass(&mut s, |_| 250.0);
    for (i, x) in s.iter_mut().enumerate() {
        *x += (TAU * (38.0 + 30.0 * decay(i, 10.0)) * t(i)).sin() * decay(i, 4.0) * 1.5;
    }
    normalise(s, 0.95)
}

fn death() -> Vec<f32> {
    let mut s = buffer(1.1);
    let mut phase = 0.0f32;
    for (i, x) in s.iter_mut().enumerate() {
        let f = 220.0 * (-t(i) * 0.7).exp();
        phase = (phase + f / RATE as f32).fract();
        *x = (TAU * phase).sin() * decay(i, 2.5);
    }
    normalise(s, 0.5)
}

/// Decaying sines: (frequency, amplitude, decay rate per second) each, from `at` seconds.
fn partials(s: &mut [f32], at: f32, modes: &[(f32, f32, f32)]) {
    let first = (at * RATE as f32) as usize;
    for (i, x) in s.iter_mut().enumerate().skip(first) {
        let tt = t(i - first);
        for (f, a, rate) in modes {
            *x += (TAU * f * tt).sin() * a * (-tt * rate).exp();
        }
    }
}

/// A feedback comb filter in place (`delay` seconds, `feedback` < 1): resonances at multiples
/// of 1 / delay, the hollow ring of a voice inside a helmet.
fn comb(s: &mut [f32], delay: f32, feedback: f32) {
    let d = (delay * RATE as f32).round() as usize;
    for i in d..s.len() {
        s[i] += feedback * s[i - d];
    }
}

/// A shield taking a blow: a dull knock of wood (a low thump and the boards' resonance) with
/// the short tick of its iron rim.
fn block() -> Vec<f32> {
    let mut s = noise_burst(0.25, 81, |i| decay(i, 38.0));
    bandpass(&mut s, |_| 340.0, 2.5);
    let mut body = noise_burst(0.25, 83, |i| decay(i, 60.0) * 0.6);
    lowpass(&mut body, |_| 700.0);
    for (i, (x, b)) in s.iter_mut().zip(body).enumerate() {
        let f = 70.0 + 45.0 * decay(i, 30.0);
        *x = *x * 2.0 + b + (TAU * f * t(i)).sin() * decay(i, 24.0) * 0.9;
    }
    partials(&mut s, 0.002, &[(1870.0, 0.09, 45.0), (2650.0, 0.07, 55.0), (3420.0, 0.05, 65.0)]);
    normalise(s, 0.8)
}

/// Steel on steel, a parry: a bright strike and a long, beating ring of high inharmonic
/// partials (hit.wav is a low thud; block.wav wood).
fn parry() -> Vec<f32> {
    let mut s = noise_burst(0.6, 87, |i| decay(i, 160.0) * 0.2);
    let mut prev = 0.0;
    for x in s.iter_mut() {
        // A first difference: the transient's energy goes high.
        let v = *x;
        *x = v - prev;
        prev = v;
    }
    partials(
        &mut s,
        0.0,
        &[
            (1480.0, 0.35, 3.5),
            (1486.0, 0.3, 4.0),
            (2212.0, 0.3, 4.5),
            (3371.0, 0.25, 6.0),
            (4650.0, 0.18, 8.0),
            (5930.0, 0.12, 11.0),
        ],
    );
    // The ring fades out before the end.
    let n = s.len() as f32;
    for (i, x) in s.iter_mut().enumerate() {
        *x *= (1.0 - i as f32 / n).min(0.1) * 10.0;
    }
    normalise(s, 0.75)
}

/// A heavy blow landing: a click, then a low, punchy thump falling in pitch, saturated.
fn impact() -> Vec<f32> {
    let mut click = noise_burst(0.3, 89, |i| decay(i, 140.0));
    lowpass(&mut click, |_| 2500.0);
    let mut rumble = noise_burst(0.3, 91, |i| decay(i, 18.0));
    lowpass(&mut rumble, |_| 260.0);
    let mut s = buffer(0.3);
    let mut phase = 0.0f32;
    for (i, x) in s.iter_mut().enumerate() {
        let f = 42.0 + 120.0 * decay(i, 25.0);
        phase = (phase + f / RATE as f32).fract();
        let thump = (TAU * phase).sin() * decay(i, 11.0) * (t(i) / 0.003).min(1.0);
        *x = (thump * 1.4 + rumble[i] * 1.6).tanh() + click[i] * 0.5;
    }
    let n = s.len() as f32;
    for (i, x) in s.iter_mut().enumerate() {
        *x *= (1.0 - i as f32 / n).min(0.1) * 10.0;
    }
    normalise(s, 0.8)
}

/// A guard broken, the shield knocked aside: a splintering crack, then its clatter, knocks of
/// wood and iron dying away.
fn guard_break() -> Vec<f32> {
    let mut n = Noise(93);
    let mut crack = noise_burst(0.5, 95, |i| decay(i, 45.0));
    bandpass(&mut crack, |i| 2600.0 - 1400.0 * (t(i) / 0.1).min(1.0), 1.4);
    let mut s = buffer(0.5);
    // Splinters: sparse clicks through the first tenth of a second.
    for (i, x) in s.iter_mut().enumerate().take((0.12 * RATE as f32) as usize) {
        if n.next() > 0.93 {
            *x += n.next() * 1.5 * decay(i, 20.0);
        }
    }
    for (x, c) in s.iter_mut().zip(&crack) {
        *x += c * 2.0;
    }
    for (i, x) in s.iter_mut().enumerate() {
        *x += (TAU * (60.0 + 60.0 * decay(i, 30.0)) * t(i)).sin() * decay(i, 20.0) * 0.8;
    }
    // The clatter: each knock a short resonant burst, the wood's low, the rim's high.
    for (k, (at, gain)) in [(0.13f32, 0.55f32), (0.21, 0.4), (0.27, 0.3), (0.35, 0.22), (0.42, 0.14)].iter().enumerate()
    {
        let mut knock = noise_burst(0.08, 97 + k as u64, |i| decay(i, 70.0));
        bandpass(&mut knock, |_| if k % 2 == 0 { 420.0 } else { 620.0 }, 3.0);
        let first = (at * RATE as f32) as usize;
        for (j, x) in knock.iter().enumerate() {
            if let Some(y) = s.get_mut(first + j) {
                *y += x * gain * 5.0;
            }
        }
        partials(&mut s, *at, &[(2300.0 + 170.0 * k as f32, gain * 0.12, 40.0), (3540.0, gain * 0.06, 55.0)]);
    }
    let len = s.len() as f32;
    for (i, x) in s.iter_mut().enumerate() {
        *x *= (1.0 - i as f32 / len).min(0.1) * 10.0;
    }
    normalise(s, 0.85)
}

/// The sentinel's shout: a deep voice (lower than the boss's) through its helmet: a comb of
/// hollow, metallic resonances over two formants.
fn sentinel_roar() -> Vec<f32> {
    let len = 1.2;
    let mut s = voice(
        len,
        99,
        0.2,
        |t| (t / 0.12).min(1.0) * ((len - t) / 0.4).clamp(0.0, 1.0),
        |t| 58.0 + 4.0 * (TAU * 4.5 * t).sin() + 6.0 * (t / len) - 10.0 * (t / len).powi(3),
    );
    let mut low = s.clone();
    bandpass(&mut low, |_| 320.0, 1.5);
    bandpass(&mut s, |i| 600.0 + 50.0 * (TAU * 1.1 * t(i)).sin(), 2.0);
    for (x, l) in s.iter_mut().zip(low) {
        *x = *x * 0.5 + l;
    }
    comb(&mut s, 0.0029, 0.55);
    comb(&mut s, 0.0041, 0.35);
    // Muffled by the helm.
    lowpass(&mut s, |_| 1400.0);
    let end = s.len() as f32;
    for (i, x) in s.iter_mut().enumerate() {
        *x *= ((1.0 - i as f32 / end) * 20.0).min(1.0);
    }
    normalise(s, 0.9)
}

/// A frequency moved to the nearest whole number of cycles per `loop_s` seconds.
fn fit(f: f32, loop_s: f32) -> f32 {
    (f * loop_s).round() / loop_s
}

/// A soft pad of detuned sines on `notes`, swelling with a period that divides the loop.
fn pad(s: &mut [f32], notes: &[f32], loop_s: f32, gain: f32) {
    for (k, n) in notes.iter().enumerate() {
        for detune in [0.997f32, 1.0, 1.003] {
            let f = fit(n * detune, loop_s);
            let swell_f = fit(1.0 / loop_s * (1 + k % 2) as f32, loop_s);
            for (i, x) in s.iter_mut().enumerate() {
                let swell = 0.6 + 0.4 * (TAU * swell_f * t(i) + k as f32).sin();
                *x += (TAU * f * t(i)).sin() * swell * gain / 3.0;
            }
        }
    }
}

fn music_title() -> Vec<f32> {
    let loop_s = 12.0;
    let mut s = buffer(loop_s);
    // D minor, low: D2 A2 D3 F3.
    pad(&mut s, &[73.42, 110.0, 146.83, 174.61], loop_s, 0.25);
    normalise(s, 0.5)
}

/// Plucked notes: each starts at its time, rings and decays within the loop.
fn plucks(s: &mut [f32], loop_s: f32, notes: &[(f32, f32)], gain: f32) {
    for (start, f) in notes {
        let f = fit(*f, loop_s);
        let first = (start * RATE as f32) as usize;
        for j in 0..(1.4 * RATE as f32) as usize {
            let i = (first + j) % s.len();
            let tt = j as f32 / RATE as f32;
            s[i] += ((TAU * f * tt).sin() + 0.3 * (TAU * 2.0 * f * tt).sin()) * (-tt * 3.5).exp() * gain;
        }
    }
}

fn music_explore() -> Vec<f32> {
    let loop_s = 12.0;
    let mut s = buffer(loop_s);
    pad(&mut s, &[73.42, 110.0], loop_s, 0.2);
    let arp = [146.83, 174.61, 220.0, 261.63, 220.0, 174.61, 146.83, 130.81];
    let notes: Vec<(f32, f32)> = (0..16).map(|k| (k as f32 * 0.75, arp[k % arp.len()])).collect();
    plucks(&mut s, loop_s, &notes, 0.22);
    normalise(s, 0.5)
}

fn music_boss() -> Vec<f32> {
    let loop_s = 8.0;
    let mut s = buffer(loop_s);
    let mut n = Noise(71);
    let beat = 0.5;
    for k in 0..16 {
        let first = (k as f32 * beat * RATE as f32) as usize;
        for j in 0..(0.45 * RATE as f32) as usize {
            let i = (first + j) % s.len();
            let tt = j as f32 / RATE as f32;
            // Kick on every beat, a noise snare on the off-beats.
            s[i] += (TAU * (50.0 + 90.0 * (-tt * 30.0).exp()) * tt).sin() * (-tt * 9.0).exp() * 0.9;
            if k % 2 == 1 {
                s[i] += n.next() * (-tt * 22.0).exp() * 0.25;
            }
        }
    }
    // The bass ostinato, a saw through a low-pass.
    let bass = [73.42, 73.42, 87.31, 77.78];
    let mut b = buffer(loop_s);
    for (i, x) in b.iter_mut().enumerate() {
        let bar = ((t(i) / 2.0) as usize) % bass.len();
        let f = fit(bass[bar], loop_s);
        *x = (2.0 * (f * t(i)).fract() - 1.0) * 0.35;
    }
    lowpass(&mut b, |_| 400.0);
    for (x, y) in s.iter_mut().zip(b) {
        *x += y;
    }
    pad(&mut s, &[146.83, 174.61, 220.0], loop_s, 0.08);
    normalise(s, 0.6)
}

/// A sound's name and the function that makes it.
type Synth = (&'static str, fn() -> Vec<f32>);

/// Every sound as (name, WAV bytes), names as `audio::SOUNDS` lists them.
pub fn all() -> Vec<(&'static str, Vec<u8>)> {
    let make: [Synth; 19] = [
        ("footstep", footstep),
        ("swing", || swing(0.32, 500.0, 2200.0, 17)),
        ("boss_swing", || swing(0.55, 160.0, 800.0, 19)),
        ("hit", hit),
        ("roll", roll),
        ("potion", potion),
        ("pickup", pickup),
        ("gate", gate),
        ("boss_roar", boss_roar),
        ("land", land),
        ("death", death),
        ("block", block),
        ("parry", parry),
        ("impact", impact),
        ("guard_break", guard_break),
        ("sentinel_roar", sentinel_roar),
        ("music_title", music_title),
        ("music_explore", music_explore),
        ("music_boss", music_boss),
    ];
    make.iter().map(|(n, f)| (*n, wav::encode(RATE, &f()))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sound_the_game_plays_is_made_finite_and_audible() {
        let all = all();
        for name in crate::audio::SOUNDS {
            let (_, bytes) = all.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} is not made"));
            let s = wav::decode(bytes, name).unwrap();
            let peak = s.samples.iter().fold(0.0f32, |m, x| m.max(x.abs()));
            assert!(peak > 0.3 && peak <= 1.0, "{name}: peak {peak}");
        }
        // Nothing clips: 16-bit samples stay off full scale.
        for (name, bytes) in &all {
            let s = wav::decode(bytes, name).unwrap().samples;
            assert!(s.iter().all(|x| x.abs() < 0.99), "{name} clips");
        }
        // Music loops join without a click: the last and first samples are close.
        for name in ["music_title", "music_explore"] {
            let (_, bytes) = all.iter().find(|(n, _)| n == &name).unwrap();
            let s = wav::decode(bytes, name).unwrap().samples;
            assert!((s[0] - s[s.len() - 1]).abs() < 0.05, "{name}: {} vs {}", s[0], s[s.len() - 1]);
        }
    }

    /// Roughly how high a sound sits: the RMS of its first difference over its own RMS
    /// (2 sin(pi f / rate) for a sine of frequency f).
    fn brightness(s: &[f32]) -> f32 {
        let e: f32 = s.iter().map(|x| x * x).sum();
        let d: f32 = s.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
        (d / e).sqrt()
    }

    #[test]
    fn the_combat_sounds_are_their_lengths_and_sound_apart() {
        let all = all();
        let get = |name: &str| {
            let (_, bytes) = all.iter().find(|(n, _)| *n == name).unwrap();
            wav::decode(bytes, name).unwrap().samples
        };
        for (name, seconds) in
            [("block", 0.25), ("parry", 0.6), ("impact", 0.3), ("guard_break", 0.5), ("sentinel_roar", 1.2)]
        {
            let s = get(name);
            let len = s.len() as f32 / RATE as f32;
            assert!((len - seconds).abs() < 0.02, "{name}: {len} s");
            // Loud enough near the start (an effect answers its blow at once), silent at the end.
            let head = s[..(0.05 * RATE as f32) as usize].iter().fold(0.0f32, |m, x| m.max(x.abs()));
            assert!(head > 0.2 || name == "sentinel_roar", "{name}: {head} in the first 50 ms");
            assert!(s[s.len() - 1].abs() < 0.02, "{name} ends on {}", s[s.len() - 1]);
        }
        let b = |n: &str| brightness(&get(n));
        // Of its energy, how much comes after the first 0.2 s.
        let rings = |n: &str| {
            let s = get(n);
            let e: f32 = s.iter().map(|x| x * x).sum();
            s.iter().skip((0.2 * RATE as f32) as usize).map(|x| x * x).sum::<f32>() / e
        };
        // The parry rings on, high above the block's knock and the hit's thud, which die at
        // once; the impact sits below the hit; the sentinel's shout below the boss's roar.
        assert!(
            rings("parry") > 0.1 && rings("hit") < 0.02 && rings("block") < 0.02,
            "{} {} {}",
            rings("parry"),
            rings("hit"),
            rings("block")
        );
        assert!(
            b("parry") > 3.0 * b("block") && b("parry") > 1.3 * b("hit"),
            "parry {} block {} hit {}",
            b("parry"),
            b("block"),
            b("hit")
        );
        assert!(b("impact") < 0.7 * b("hit"), "impact {} hit {}", b("impact"), b("hit"));
        assert!(
            b("sentinel_roar") < b("boss_roar"),
            "sentinel_roar {} boss_roar {}",
            b("sentinel_roar"),
            b("boss_roar")
        );
        assert!(b("guard_break") > b("block"), "guard_break {} block {}", b("guard_break"), b("block"));
    }
}
