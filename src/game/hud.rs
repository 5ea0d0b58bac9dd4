//! What the overlay shows during play: HP and stamina bars with a trail of recent loss, the
//! potion count, the boss's name and HP bar during the fight, and banners (the fight's
//! start, a gate moving, VICTORY, YOU DIED). Sizes follow the window's scale factor.

use super::hero::{MAX_HP, MAX_STAMINA};
use super::world::{GameEvent, GateRole, Phase, World, BOSS_NAME};
use crate::ui::canvas::srgb;
use crate::ui::{Align, Canvas, FontFace, Sprite};

/// Seconds a banner stays (fading in and out).
const BANNER_TIME: f32 = 3.0;

#[derive(Clone, Debug, Default)]
pub struct Hud {
    /// Bars' trails: the value shown as "just lost", easing down to the real one.
    hp_trail: f32,
    boss_trail: f32,
    /// The banner on screen and its age.
    banner: Option<(String, f32, [f32; 4])>,
}

impl Hud {
    pub fn new() -> Hud {
        Hud { hp_trail: MAX_HP, boss_trail: 0.0, banner: None }
    }

    /// Follows the world: trails ease, events raise banners.
    pub fn update(&mut self, world: &World, new_events: &[GameEvent], dt: f32) {
        let ease = |trail: &mut f32, value: f32| {
            *trail = if *trail < value { value } else { (*trail - 40.0 * dt).max(value) };
        };
        ease(&mut self.hp_trail, world.hero.hp);
        if let Some(b) = world.boss() {
            if world.phase == Phase::BossFight && self.boss_trail == 0.0 {
                self.boss_trail = b.hp;
            }
            ease(&mut self.boss_trail, b.hp);
        }
        for e in new_events {
            let banner = match e {
                GameEvent::BossFightStarted => {
                    Some((world.boss().map_or(BOSS_NAME, |b| b.kind.title()).to_string(), srgb(0.85, 0.2, 0.15, 1.0)))
                }
                GameEvent::GateMoved(GateRole::Hall) => Some(("The gate opens".into(), srgb(0.9, 0.85, 0.7, 1.0))),
                GameEvent::Outcome(Phase::Victory) => Some(("VICTORY".into(), srgb(0.95, 0.8, 0.35, 1.0))),
                GameEvent::Outcome(Phase::Death) => Some(("YOU DIED".into(), srgb(0.75, 0.05, 0.05, 1.0))),
                _ => None,
            };
            if let Some((text, color)) = banner {
                self.banner = Some((text, 0.0, color));
            }
        }
        if let Some((_, t, _)) = &mut self.banner {
            *t += dt;
        }
        // The outcome's banner stays up; others go.
        if let Some((text, t, _)) = &self.banner {
            let lasting = text == "VICTORY" || text == "YOU DIED";
            if *t > BANNER_TIME && !lasting {
                self.banner = None;
            }
        }
    }

    pub fn draw(&self, world: &World, c: &mut Canvas<'_>) {
        let s = c.scale;
        let (x, y) = (24.0 * s, 22.0 * s);
        let w = 300.0 * s;
        c.bar(x, y, w, 14.0 * s, world.hero.hp / MAX_HP, self.hp_trail / MAX_HP, srgb(0.7, 0.08, 0.06, 1.0));
        c.bar(x, y + 22.0 * s, w * 0.8, 8.0 * s, world.hero.stamina / MAX_STAMINA, 0.0, srgb(0.25, 0.6, 0.25, 1.0));
        // The potions: an icon and the count.
        let icon = 34.0 * s;
        let py = y + 40.0 * s;
        c.sprite(Sprite::Potion, x - 4.0 * s, py, icon, icon, srgb(0.85, 0.12, 0.1, 1.0));
        c.shadowed(
            FontFace::Sans,
            22.0 * s,
            x + icon,
            py + 5.0 * s,
            Align::Left,
            srgb(0.95, 0.92, 0.85, 1.0),
            &format!("x {}", world.hero.potions),
        );
        if world.phase == Phase::BossFight {
            if let Some(b) = world.boss().filter(|b| b.alive()) {
                let bw = c.width * 0.6;
                let bx = (c.width - bw) * 0.5;
                let by = c.height - 60.0 * s;
                c.shadowed(
                    FontFace::SerifBold,
                    22.0 * s,
                    bx,
                    by - 30.0 * s,
                    Align::Left,
                    srgb(0.92, 0.88, 0.8, 1.0),
                    b.kind.title(),
                );
                let max = b.kind.max_hp();
                c.bar(bx, by, bw, 10.0 * s, b.hp / max, self.boss_trail / max, srgb(0.6, 0.05, 0.05, 1.0));
            }
        }
        if let Some((text, t, color)) = &self.banner {
            let fade_in = (t / 0.6).min(1.0);
            let fade_out =
                if text == "VICTORY" || text == "YOU DIED" { 1.0 } else { ((BANNER_TIME - t) / 0.6).clamp(0.0, 1.0) };
            let a = fade_in.min(fade_out);
            let size = 64.0 * s;
            let cy = c.height * 0.42;
            c.sprite(Sprite::Band, 0.0, cy - size * 0.9, c.width, size * 2.2, [0.0, 0.0, 0.0, 0.7 * a]);
            let mut col = *color;
            col[3] *= a;
            c.shadowed(FontFace::SerifBold, size, c.width * 0.5, cy - size * 0.55, Align::Centre, col, text);
        }
    }
}
