//! The game's random numbers: one seeded generator (SplitMix64), so that the same seed and
//! the same inputs give the same game. Nothing in the simulation reads a clock or the OS.

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    state: u64,
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng { state: seed ^ 0x9E37_79B9_7F4A_7C15 }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f32) -> bool {
        self.unit() < p
    }
}

/// Smooth noise in [-1, 1] along `t` for channel `channel` of `seed`: hashed values at whole
/// steps of `t`, blended with a smoothstep. The camera shake uses it (replays shake alike).
pub fn noise(seed: u64, channel: u32, t: f32) -> f32 {
    let hash = |i: i64| -> f32 {
        let mut r = Rng::new(seed ^ ((channel as u64) << 40) ^ (i as u64).wrapping_mul(0xA24B_AED4_963E_E407));
        r.unit() * 2.0 - 1.0
    };
    let i = t.floor() as i64;
    let f = t - t.floor();
    let s = f * f * (3.0 - 2.0 * f);
    hash(i) * (1.0 - s) + hash(i + 1) * s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_numbers_and_units_stay_in_range() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        for _ in 0..1000 {
            let x = a.unit();
            assert_eq!(x, b.unit());
            assert!((0.0..1.0).contains(&x));
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }

    #[test]
    fn noise_is_continuous_and_bounded() {
        let mut last = noise(3, 0, 0.0);
        for k in 1..2000 {
            let v = noise(3, 0, k as f32 * 0.01);
            assert!((-1.0..=1.0).contains(&v));
            assert!((v - last).abs() < 0.05, "jump at {k}");
            last = v;
        }
    }
}
