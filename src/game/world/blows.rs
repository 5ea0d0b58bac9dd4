//! Blows landing: live hit boxes against hurt boxes, what the hero's swing does to an enemy
//! (poise, knockback, hit-stop), what an enemy's blow does to the hero (its shield, a parry),
//! and the dangerous blows winding up that the HUD marks on the floor.

use glam::Vec3;

use super::{GameEvent, Telegraph, World};
use crate::game::combat::{hitstop_ticks, PARRY_HITSTOP};
use crate::game::hero::{facing, Blow, HeroState, Received};

impl World {
    /// Live hit boxes against hurt boxes: each swing hits each target once. The hero's blows
    /// wear poise and shove; enemies' blows meet the hero's shield or not (`Hero::receive`);
    /// a landed blow stops both for a moment (hit-stop). Returns the enemies the hero's swing
    /// hit (index, damage), for their `on_hit` and transitions, and those whose blow was
    /// parried (they reel).
    pub(super) fn resolve_attacks(&mut self) -> (Vec<(usize, f32)>, Vec<usize>) {
        let mut landed = Vec::new();
        let mut parried = Vec::new();
        if let HeroState::Attack { attack, .. } = &mut self.hero.state {
            if attack.live() {
                let centre = attack.hit_centre(self.hero.feet, facing(self.hero.yaw));
                for id in self.physics.hurt_boxes_in_ball(centre, attack.def.radius, &self.hero_body) {
                    if id == 0 || attack.hit.contains(&id) {
                        continue;
                    }
                    attack.hit.push(id);
                    let i = id as usize - 1;
                    let Some(e) = self.enemies.get_mut(i) else { continue };
                    if e.take_blow(attack.def.damage, attack.def.poise) {
                        landed.push((i, attack.def.damage));
                        // A heavy body moves less (the soldier's girth is the measure).
                        let away = e.direction_to(self.hero.feet) * -1.0;
                        let heft = (e.body.radius / 0.38).max(1.0);
                        e.push = away * attack.def.knockback / (heft * heft);
                        let stop = hitstop_ticks(attack.def.damage);
                        e.hitstop = e.hitstop.max(stop);
                        self.hero.hitstop = self.hero.hitstop.max(stop);
                        if stop > 3 {
                            self.events.push(GameEvent::Sound { name: "impact", at: e.feet });
                        }
                    }
                }
            }
        }
        for (i, e) in self.enemies.iter_mut().enumerate() {
            let alive = e.alive();
            let Some(a) = &mut e.attack else { continue };
            if !a.live() || !alive || a.hit.contains(&0) {
                continue;
            }
            let centre = a.hit_centre(e.feet, facing(e.yaw));
            if !self.physics.hurt_boxes_in_ball(centre, a.def.radius, &e.body).contains(&0) {
                continue;
            }
            a.hit.push(0);
            let away = Vec3::new(self.hero.feet.x - e.feet.x, 0.0, self.hero.feet.z - e.feet.z).normalize_or_zero();
            let blow = Blow {
                from: e.feet,
                damage: a.def.damage,
                stagger: a.def.stagger,
                push: away * a.def.knockback,
                unblockable: a.def.unblockable,
            };
            let shield = self.hero.feet + facing(self.hero.yaw) * 0.45 + Vec3::Y * 1.2;
            let stop = match self.hero.receive(blow) {
                Received::Missed => 0,
                Received::Hit => {
                    self.events.push(GameEvent::HeroHit);
                    self.events.push(GameEvent::Sound { name: "hit", at: self.hero.feet });
                    self.events.push(GameEvent::Sparks(self.hero.feet + Vec3::Y * 1.2));
                    if a.def.damage >= 30.0 {
                        self.events.push(GameEvent::Sound { name: "impact", at: self.hero.feet });
                    }
                    hitstop_ticks(a.def.damage)
                }
                Received::Blocked => {
                    self.events.push(GameEvent::Blocked(shield));
                    self.events.push(GameEvent::Sound { name: "block", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    3
                }
                Received::GuardBroken => {
                    self.events.push(GameEvent::GuardBroken);
                    self.events.push(GameEvent::Sound { name: "guard_break", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    6
                }
                Received::Parried => {
                    self.events.push(GameEvent::Parried(shield));
                    self.events.push(GameEvent::Sound { name: "parry", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    self.events.push(GameEvent::Sparks(shield + Vec3::Y * 0.2));
                    let reel = if self.brains.has_state(e.kind, "stagger") { "stagger" } else { "damage" };
                    if self.brains.has_state(e.kind, reel) {
                        e.parried(reel);
                        parried.push(i);
                    }
                    PARRY_HITSTOP
                }
            };
            e.hitstop = e.hitstop.max(stop);
            self.hero.hitstop = self.hero.hitstop.max(stop);
        }
        (landed, parried)
    }

    /// The dangerous blows winding up now (what the HUD marks on the floor).
    pub fn telegraphs(&self) -> Vec<Telegraph> {
        let mut out = Vec::new();
        for e in self.enemies.iter().filter(|e| e.alive() && e.active && !e.despawned) {
            let Some(a) = &e.attack else { continue };
            if a.t >= a.def.window.0 || !(a.def.around || a.def.unblockable) {
                continue;
            }
            let centre = match e.leap {
                Some((_, to, _, _)) => to,
                None => e.feet + if a.def.around { Vec3::ZERO } else { facing(e.yaw) * a.def.reach },
            };
            out.push(Telegraph {
                centre,
                radius: a.def.radius,
                progress: (a.t / a.def.window.0.max(1e-3)).clamp(0.0, 1.0),
                unblockable: a.def.unblockable,
            });
        }
        out
    }
}
