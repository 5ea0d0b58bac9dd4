//! What the overlay shows during play: HP and stamina bars with a trail of recent loss, the
//! potion count, the boss's and the gatekeeper's names and HP bars while they fight, the
//! lock-on's mark on its enemy, rings on the floor where an unblockable blow will land, and
//! banners (a fight's start, a gate moving, a parry, VICTORY, YOU DIED). Sizes follow the
//! window's scale factor.

use glam::{Mat4, Vec3};

use super::debug_view::{polyline, project, ring, Dots};
use super::enemy::{Enemy, Role, BOSS_NAME};
use super::hero::{MAX_HP, MAX_STAMINA};
use super::world::{GameEvent, GateRole, Phase, World};
use crate::ui::canvas::srgb;
use crate::ui::{Align, Canvas, FontFace, Sprite};

/// Seconds a banner stays (fading in and out).
const BANNER_TIME: f32 = 3.0;

#[derive(Clone, Debug, Default)]
pub struct Hud {
    /// Bars' trails: the value shown as "just lost", easing down to the real one.
    hp_trail: f32,
    boss_trail: f32,
    keeper_trail: f32,
    /// Seconds since the last parry (a flash on the stamina bar's end), and since a block.
    parried: f32,
    /// The banner on screen and its age.
    banner: Option<(String, f32, [f32; 4])>,
}

impl Hud {
    pub fn new() -> Hud {
        Hud { hp_trail: MAX_HP, boss_trail: 0.0, keeper_trail: 0.0, parried: 10.0, banner: None }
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
        if let Some(k) = gatekeeper(world) {
            if self.keeper_trail == 0.0 {
                self.keeper_trail = k.hp;
            }
            ease(&mut self.keeper_trail, k.hp);
        }
        self.parried += dt;
        for e in new_events {
            if matches!(e, GameEvent::Parried(_)) {
                self.parried = 0.0;
            }
            let banner = match e {
                GameEvent::GatekeeperEngaged(id) => world
                    .enemies
                    .iter()
                    .find(|k| k.id == *id)
                    .map(|k| (k.kind.title().to_string(), srgb(0.8, 0.55, 0.2, 1.0))),
                GameEvent::GateMoved(GateRole::Arena) if world.phase == Phase::Exploring => {
                    Some(("The way to the arena opens".into(), srgb(0.9, 0.85, 0.7, 1.0)))
                }
                GameEvent::HeroFell => Some(("YOU DIED".into(), srgb(0.75, 0.05, 0.05, 1.0))),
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
            let lasting = (text == "VICTORY" || text == "YOU DIED") && world.phase != Phase::BossFight;
            if *t > BANNER_TIME && !lasting {
                self.banner = None;
            }
        }
    }

    /// Draws the HUD over the scene seen through `view_proj` (world to clip space: the
    /// lock-on's mark and the floor's rings are drawn where they are in the world).
    pub fn draw(&self, world: &World, view_proj: Mat4, c: &mut Canvas<'_>) {
        self.draw_in_world(world, view_proj, c);
        let s = c.scale;
        let (x, y) = (24.0 * s, 22.0 * s);
        let w = 300.0 * s;
        c.bar(x, y, w, 14.0 * s, world.hero.hp / MAX_HP, self.hp_trail / MAX_HP, srgb(0.7, 0.08, 0.06, 1.0));
        // The stamina bar flashes white on a parry and dims while the shield is up.
        let flash = (1.0 - self.parried / 0.4).clamp(0.0, 1.0);
        let green = if world.hero.blocking() { [0.18, 0.42, 0.2] } else { [0.25, 0.6, 0.25] };
        let tint = |g: f32| g + (1.0 - g) * flash;
        c.bar(
            x,
            y + 22.0 * s,
            w * 0.8,
            8.0 * s,
            world.hero.stamina / MAX_STAMINA,
            0.0,
            srgb(tint(green[0]), tint(green[1]), tint(green[2]), 1.0),
        );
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
                let title = srgb(0.92, 0.88, 0.8, 1.0);
                let style = FoeBar { share: 0.6, title_px: 22.0, rise: 30.0, height: 10.0, title };
                style.draw(c, b, self.boss_trail, srgb(0.6, 0.05, 0.05, 1.0));
            }
        }
        if world.phase == Phase::Exploring {
            if let Some(k) = gatekeeper(world) {
                let title = srgb(0.92, 0.85, 0.72, 1.0);
                let style = FoeBar { share: 0.5, title_px: 20.0, rise: 28.0, height: 9.0, title };
                style.draw(c, k, self.keeper_trail, srgb(0.62, 0.32, 0.06, 1.0));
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

/// How a foe's name and HP bar look at the bottom of the screen (the boss's, a gatekeeper's):
/// the bar's share of the screen's width, the name's size and how far over the bar it sits,
/// the bar's height (logical pixels), and the name's colour.
struct FoeBar {
    share: f32,
    title_px: f32,
    rise: f32,
    height: f32,
    title: [f32; 4],
}

impl FoeBar {
    /// `e`'s name and its HP bar in `fill`, with the trail of recent loss at `trail`.
    fn draw(&self, c: &mut Canvas<'_>, e: &Enemy, trail: f32, fill: [f32; 4]) {
        let s = c.scale;
        let bw = c.width * self.share;
        let bx = (c.width - bw) * 0.5;
        let by = c.height - 60.0 * s;
        c.shadowed(
            FontFace::SerifBold,
            self.title_px * s,
            bx,
            by - self.rise * s,
            Align::Left,
            self.title,
            e.kind.title(),
        );
        let max = e.kind.max_hp();
        c.bar(bx, by, bw, self.height * s, e.hp / max, trail / max, fill);
    }
}

/// The gatekeeper fighting the hero: one that has noticed it and still stands.
fn gatekeeper(world: &World) -> Option<&Enemy> {
    world.enemies.iter().find(|e| e.kind.role() == Role::Gatekeeper && e.alive() && world.engaged.contains(&e.id))
}

impl Hud {
    /// What the HUD marks in the world: rings on the floor under the blows that only a roll
    /// escapes (closing in as they wind up), and a mark over the enemy locked on.
    fn draw_in_world(&self, world: &World, view_proj: Mat4, c: &mut Canvas<'_>) {
        let s = c.scale;
        for t in world.telegraphs() {
            // The ring of its reach, and a second one closing in on it as the blow comes.
            let floor = t.centre + Vec3::Y * 0.06;
            let red = srgb(0.95, 0.25, 0.1, 0.85);
            let dots = Dots { step: 7.0 * s, size: 3.0 * s, colour: red };
            polyline(c, view_proj, &ring(floor, Vec3::X, Vec3::Z, t.radius), dots, 64);
            let closing = t.radius * (1.6 - 0.6 * t.progress);
            let faint = Dots { step: 10.0 * s, size: 2.0 * s, colour: srgb(0.95, 0.55, 0.2, 0.5 + 0.4 * t.progress) };
            polyline(c, view_proj, &ring(floor, Vec3::X, Vec3::Z, closing), faint, 64);
        }
        if let Some(e) = world.locked() {
            let top = e.feet + Vec3::Y * (e.body.centre_offset() + 0.15);
            if let Some(p) = project(view_proj, top, c) {
                let r = 9.0 * s;
                let col = srgb(1.0, 0.92, 0.6, 0.95);
                // A diamond of four dots around a centre one.
                for (dx, dy) in [(0.0, -r), (r, 0.0), (0.0, r), (-r, 0.0)] {
                    c.rect(p.x + dx - 2.0 * s, p.y + dy - 2.0 * s, 4.0 * s, 4.0 * s, col);
                }
                c.rect(p.x - 3.0 * s, p.y - 3.0 * s, 6.0 * s, 6.0 * s, srgb(1.0, 0.75, 0.3, 1.0));
                if e.kind.role() == Role::Guard {
                    let max = e.kind.max_hp();
                    c.bar(p.x - 24.0 * s, p.y - r - 10.0 * s, 48.0 * s, 4.0 * s, e.hp / max, 0.0, col);
                }
            }
        }
    }
}
