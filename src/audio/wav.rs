//! WAV files: 16-bit PCM, mono or stereo (read as mono), written by the bake and read by the
//! mixer. A file that is not one gets an error naming it and what is wrong.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct WavError {
    pub file: String,
    pub message: String,
}

/// Samples in [-1, 1] at `rate` Hz.
#[derive(Clone, Debug, PartialEq)]
pub struct Sound {
    pub rate: u32,
    pub samples: Vec<f32>,
}

/// A mono 16-bit PCM WAV file of `samples` (clamped to [-1, 1]).
pub fn encode(rate: u32, samples: &[f32]) -> Vec<u8> {
    let data_len = (samples.len() * 2) as u32;
    let mut b = Vec::with_capacity(44 + data_len as usize);
    b.extend(b"RIFF");
    b.extend((36 + data_len).to_le_bytes());
    b.extend(b"WAVEfmt ");
    b.extend(16u32.to_le_bytes());
    b.extend(1u16.to_le_bytes()); // PCM
    b.extend(1u16.to_le_bytes()); // mono
    b.extend(rate.to_le_bytes());
    b.extend((rate * 2).to_le_bytes());
    b.extend(2u16.to_le_bytes());
    b.extend(16u16.to_le_bytes());
    b.extend(b"data");
    b.extend(data_len.to_le_bytes());
    for s in samples {
        let v = if s.is_finite() { s.clamp(-1.0, 1.0) } else { 0.0 };
        b.extend(((v * 32767.0).round() as i16).to_le_bytes());
    }
    b
}

pub fn decode(bytes: &[u8], file: &str) -> Result<Sound, WavError> {
    let err = |m: &str| WavError { file: file.to_string(), message: m.to_string() };
    if bytes.len() < 12 || &bytes[0..4] != b"RIFF" || &bytes[8..12] != b"WAVE" {
        return Err(err("not a WAV file (no RIFF/WAVE header)"));
    }
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let mut at = 12;
    let mut format: Option<(u16, u16, u32, u16)> = None;
    while at + 8 <= bytes.len() {
        let id = &bytes[at..at + 4];
        let len = u32_at(at + 4) as usize;
        let body = at + 8;
        if body + len > bytes.len() {
            return Err(err(&format!("chunk '{}' runs past the end of the file", String::from_utf8_lossy(id))));
        }
        match id {
            b"fmt " if len >= 16 => {
                format = Some((u16_at(body), u16_at(body + 2), u32_at(body + 4), u16_at(body + 14)))
            }
            b"data" => {
                let (tag, channels, rate, bits) = format.ok_or_else(|| err("data before the fmt chunk"))?;
                if tag != 1 || bits != 16 {
                    return Err(err(&format!("format {tag} with {bits} bits (only 16-bit PCM is read)")));
                }
                if !(1..=2).contains(&channels) || !(8000..=192_000).contains(&rate) {
                    return Err(err(&format!("{channels} channels at {rate} Hz is not supported")));
                }
                let frame = 2 * channels as usize;
                let samples = bytes[body..body + len]
                    .chunks_exact(frame)
                    .map(|f| {
                        let l = i16::from_le_bytes([f[0], f[1]]) as f32 / 32768.0;
                        if channels == 2 {
                            (l + i16::from_le_bytes([f[2], f[3]]) as f32 / 32768.0) * 0.5
                        } else {
                            l
                        }
                    })
                    .collect();
                return Ok(Sound { rate, samples });
            }
            _ => {}
        }
        at = body + len + (len & 1);
    }
    Err(err("no data chunk"))
}

pub fn load(path: &Path) -> Result<Sound, WavError> {
    let name = path.display().to_string();
    // A regular file of bounded size: ten minutes of 48 kHz stereo 16-bit is 110 MiB.
    let bytes =
        crate::bounded_read::read_bytes(path, 128 << 20).map_err(|message| WavError { file: name.clone(), message })?;
    decode(&bytes, &name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_bad_files_name_themselves() {
        let s: Vec<f32> = (0..1000).map(|i| (i as f32 * 0.05).sin() * 0.5).collect();
        let back = decode(&encode(22050, &s), "t.wav").unwrap();
        assert_eq!(back.rate, 22050);
        assert!(back.samples.iter().zip(&s).all(|(a, b)| (a - b).abs() < 1e-4));
        let e = decode(b"hello", "bad.wav").unwrap_err();
        assert!(e.to_string().starts_with("bad.wav: not a WAV"), "{e}");
        let mut truncated = encode(22050, &s);
        truncated.truncate(100);
        assert!(decode(&truncated, "cut.wav").unwrap_err().message.contains("past the end"));
        assert!(load(Path::new("/nonexistent/x.wav")).unwrap_err().message.contains("cannot read"));
    }
}
