//! The sentinel's clips: key poses of the body and of the greatsword (in the chest's frame),
//! eased between; the arms are solved so both fists hold the grip. The keys themselves (what
//! a key is, the guard, and the key poses of its attacks, hits and death) are in
//! `sentinel_keys`.

use std::f32::consts::TAU;

use glam::{Quat, Vec3};

use super::arms::{hold, sword_turn};
use super::clips::{gait, smooth, ClipDef};
use super::sentinel_keys::{Ease, Key, CLEAVE, DEATH, FLINCH, GUARD, STAGGER, SWEEP, THRUST};
use super::skeleton::*;

impl Key {
    fn lerp(&self, b: &Key, f: f32) -> Key {
        let l = |x: f32, y: f32| x + (y - x) * f;
        Key {
            t: l(self.t, b.t),
            ease: b.ease,
            hips: self.hips.lerp(b.hips, f),
            pelvis: self.pelvis.lerp(b.pelvis, f),
            spine: self.spine.lerp(b.spine, f),
            chest: self.chest.lerp(b.chest, f),
            head: self.head.lerp(b.head, f),
            thigh: [l(self.thigh[0], b.thigh[0]), l(self.thigh[1], b.thigh[1])],
            shin: [l(self.shin[0], b.shin[0]), l(self.shin[1], b.shin[1])],
            spread: l(self.spread, b.spread),
            hilt: self.hilt.lerp(b.hilt, f),
            blade: self.blade,
            edge: self.edge,
            elbow: self.elbow.lerp(b.elbow, f),
            release: l(self.release, b.release),
        }
    }

    fn sword(&self) -> Quat {
        sword_turn(self.blade, self.edge)
    }

    /// The body's pose (the arms left at rest).
    fn body(&self) -> Pose {
        let mut p = Pose::rest();
        for (j, r) in [(HIPS, self.pelvis), (SPINE, self.spine), (CHEST, self.chest), (HEAD, self.head)] {
            p.y(j, r.y).x(j, r.x).z(j, r.z);
        }
        p.z(THIGH_L, self.spread).x(THIGH_L, self.thigh[0]).x(SHIN_L, self.shin[0]);
        p.z(THIGH_R, -self.spread).x(THIGH_R, self.thigh[1]).x(SHIN_R, self.shin[1]);
        p.hips = self.hips;
        p
    }

    fn pose(&self, sword: Quat) -> Pose {
        let mut p = self.body();
        hold(&mut p, self.hilt, sword, self.elbow, self.release);
        p
    }
}

/// The pose at `t` between the keys (the first at 0, the last at the clip's end).
fn play(keys: &[Key], t: f32) -> Pose {
    let i = keys.iter().rposition(|k| k.t <= t).unwrap_or(0).min(keys.len() - 2);
    let (a, b) = (&keys[i], &keys[i + 1]);
    let u = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
    let f = match b.ease {
        Ease::Smooth => smooth(u),
        Ease::Into => 2.0 * smooth(0.5 * u),
        Ease::OutOf => 2.0 * smooth(0.5 + 0.5 * u) - 1.0,
    };
    a.lerp(b, f).pose(a.sword().slerp(b.sword(), f))
}

fn sentinel_idle(t: f32, len: f32) -> Pose {
    let s = (t / len * TAU).sin();
    let mut k = GUARD;
    k.hips.y += 0.006 * s;
    k.chest.x += 0.02 * s;
    k.head.x -= 0.015 * s;
    k.hilt.y += 0.008 * s;
    k.pose(k.sword())
}

/// Walking and running: the legs and the body's sway of `gait`, the sword held in guard
/// (walking) or slanted across the chest, point up (running).
fn sentinel_gait(t: f32, len: f32, stride: f32, lean: f32, carry: &Key) -> Pose {
    let mut p = gait(t, len, stride, lean);
    let bob = (t / len * TAU * 2.0).sin();
    hold(&mut p, carry.hilt + Vec3::Y * 0.01 * bob, carry.sword(), carry.elbow, 0.0);
    p
}

fn sentinel_walk(t: f32, len: f32) -> Pose {
    sentinel_gait(t, len, 0.4, 0.06, &GUARD)
}

fn sentinel_run(t: f32, len: f32) -> Pose {
    let carry = Key {
        hilt: Vec3::new(0.02, 1.2, 0.3),
        blade: Vec3::new(0.45, 0.85, 0.15),
        edge: Vec3::new(0.0, 0.0, 1.0),
        ..GUARD
    };
    sentinel_gait(t, len, 0.7, 0.22, &carry)
}

fn sweep(t: f32, _: f32) -> Pose {
    play(SWEEP, t)
}
fn cleave(t: f32, _: f32) -> Pose {
    play(CLEAVE, t)
}
fn thrust(t: f32, _: f32) -> Pose {
    play(THRUST, t)
}
fn sentinel_hit(t: f32, _: f32) -> Pose {
    play(FLINCH, t)
}
fn stagger(t: f32, _: f32) -> Pose {
    play(STAGGER, t)
}
fn sentinel_death(t: f32, _: f32) -> Pose {
    play(DEATH, t)
}

/// The sentinel's clips; the attacks' windows (wind-up, strike) are what the game's attack
/// tables time against, and the key poses (`sentinel_keys.rs`) are placed on them.
pub(super) const SENTINEL_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 3.0, pose: sentinel_idle },
    ClipDef { name: "walk", length: 1.6, pose: sentinel_walk },
    ClipDef { name: "run", length: 1.0, pose: sentinel_run },
    ClipDef { name: "sweep", length: 1.0, pose: sweep },
    ClipDef { name: "cleave", length: 1.4, pose: cleave },
    ClipDef { name: "thrust", length: 1.3, pose: thrust },
    ClipDef { name: "hit", length: 0.6, pose: sentinel_hit },
    ClipDef { name: "stagger", length: 1.2, pose: stagger },
    ClipDef { name: "death", length: 2.5, pose: sentinel_death },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::content::characters::arms::{FIST, LEFT_GRIP, POINT};
    use crate::content::characters::Figure;

    fn clip(name: &str) -> &'static ClipDef {
        SENTINEL_CLIPS.iter().find(|c| c.name == name).unwrap()
    }

    /// The sword's point, in metres of the sentinel (its scale applied).
    fn point(p: &Pose) -> Vec3 {
        let (at, turn) = world(p)[HAND_R];
        (at + turn * (FIST + Vec3::Z * POINT)) * Figure::Sentinel.build().0
    }

    /// How far the left fist is from its place on the grip, and how far its turn is from the
    /// right fist's (rest-skeleton metres, radians).
    fn grip_error(p: &Pose) -> (f32, f32) {
        let w = world(p);
        let fist = |j: usize| w[j].0 + w[j].1 * FIST;
        let want = fist(HAND_R) + w[HAND_R].1 * (Vec3::NEG_Z * LEFT_GRIP);
        (fist(HAND_L).distance(want), w[HAND_L].1.angle_between(w[HAND_R].1))
    }

    #[test]
    fn the_sentinel_holds_its_sword_in_both_hands() {
        for c in SENTINEL_CLIPS {
            for k in 0..=(c.length * 60.0).round() as usize {
                let t = k as f32 / 60.0;
                let p = (c.pose)(t, c.length);
                assert!(p.rot.iter().all(|q| q.is_finite() && q.is_normalized()), "{} at {t}", c.name);
                // The stagger and the death let go with the left hand.
                let letting_go = (c.name == "stagger" && t > 0.0 && t < 0.9) || (c.name == "death" && t > 0.0);
                if !letting_go {
                    let (e, a) = grip_error(&p);
                    assert!(e < 0.01 && a < 0.01, "{} at {t}: the left fist is {e} m and {a} rad off the grip", c.name);
                }
            }
        }
    }

    #[test]
    fn the_sentinels_loops_join_and_its_attacks_start_and_end_in_guard() {
        let same = |a: &Pose, b: &Pose| {
            a.rot.iter().zip(&b.rot).all(|(x, y)| x.abs_diff_eq(*y, 1e-4) || x.abs_diff_eq(-*y, 1e-4))
        };
        for c in SENTINEL_CLIPS.iter().filter(|c| c.name != "death") {
            let (a, b) = ((c.pose)(0.0, c.length), (c.pose)(c.length, c.length));
            assert!(same(&a, &b) && a.hips.abs_diff_eq(b.hips, 1e-4), "{}: the end is not the start", c.name);
        }
        let guard = sentinel_idle(0.0, 3.0);
        for name in ["sweep", "cleave", "thrust", "hit", "stagger"] {
            let c = clip(name);
            assert!(same(&(c.pose)(0.0, c.length), &guard), "{name} does not start in guard");
        }
    }

    /// The sword's point moves fastest inside each attack's strike, and is far slower in the
    /// wind-up: the game's attack windows are timed on these clips.
    #[test]
    fn the_sentinels_strikes_land_in_their_windows() {
        // (clip, strike start and end, least mean speed of the point in the strike and least
        // ratio to the wind-up's: a thrust's point travels less than a swing's).
        let attacks =
            [("sweep", 0.45, 0.65, 8.0, 3.0), ("cleave", 0.75, 0.95, 8.0, 3.0), ("thrust", 0.55, 0.8, 4.0, 2.5)];
        for (name, wind, strike, least, ratio) in attacks {
            let c = clip(name);
            let dt = 1.0 / 120.0;
            let speeds: Vec<(f32, f32)> = (0..(c.length / dt) as usize)
                .map(|k| {
                    let t = k as f32 * dt;
                    let a = point(&(c.pose)(t, c.length));
                    let b = point(&(c.pose)(t + dt, c.length));
                    (t + dt * 0.5, a.distance(b) / dt)
                })
                .collect();
            let fastest = speeds.iter().fold((0.0, 0.0), |m, s| if s.1 > m.1 { *s } else { m });
            assert!(fastest.0 > wind && fastest.0 < strike, "{name}: fastest at {} s", fastest.0);
            let mean = |a: f32, b: f32| {
                let v: Vec<f32> = speeds.iter().filter(|s| s.0 > a && s.0 < b).map(|s| s.1).collect();
                v.iter().sum::<f32>() / v.len() as f32
            };
            let (windup, blow) = (mean(0.0, wind), mean(wind, strike));
            assert!(
                blow > ratio * windup,
                "{name}: the strike ({blow} m/s) is not much faster than the wind-up ({windup})"
            );
            assert!(blow > least, "{name}: the strike's point moves at {blow} m/s");
        }
        // The cleave: the point high over the head at the end of the raise, in the ground after.
        let c = clip("cleave");
        assert!(point(&(c.pose)(0.75, c.length)).y > 3.0);
        for t in [0.95, 1.0, 1.1] {
            let y = point(&(c.pose)(t, c.length)).y;
            assert!(y < 0.05 && y > -0.25, "the cleave's point at {t} s is at {y} m");
        }
    }
}
