//! The characters' bodies outside the physics engine: every character (the hero and each
//! enemy) is an upright capsule in one table, and what a hundred of them need each tick is
//! answered here in a few microseconds instead of by a hundred character controllers and a
//! broad phase of a hundred moving colliders (docs/perf.md, "The crowd's movement"):
//!
//! - **Walking on the navigation grid** (`walk`): an enemy moves over the level's grid
//!   (`nav/`, built for its radius) instead of shape-casting against the level. The grid's
//!   standable cells are those whose centre a body of the grid's radius clears, so a body may
//!   stand anywhere between the centres of cells it can walk between (a side, or a whole
//!   square of four), and only on the centre line next to a cell it cannot enter (a wall, a
//!   ledge, a closed gate): it slides along such lines, climbs what the grid climbs (steps of
//!   at most `MAX_STEP`), and its floor is the height between the cells' floors.
//! - **Keeping apart** (`Crowd::keep_apart`): a move is pushed out of the other bodies near
//!   where it ends (found through a uniform spatial hash), so a crowd pressing on one point
//!   forms rings around it instead of a stack; bodies already overlapping (a spawn on top
//!   of another) come apart at `PUSH_OUT` a tick. The hero's move is kept off the enemies
//!   the same way before its character controller resolves it against the level.
//! - **Hurt boxes** (`Crowd::hurt_in_ball`): a ball against each capsule grown by the hurt
//!   box's margin.
//!
//! Everything is ordered (the table's order, the hash built by counting sort): no hash map
//!
//! The table and its queries are here; walking on the grid is in `walk`.

mod walk;

use glam::{Vec2, Vec3};

pub use walk::{nearest_standable, walk, Footing, Ground, OFF_FLOOR};

/// A hurt box is the body grown by this much around (and half of it above and below).
pub const HURT_MARGIN: f32 = 0.1;
/// How far apart two overlapping bodies come a tick at most (metres).
pub const PUSH_OUT: f32 = 0.03;
/// The spatial hash's cell (metres).
const HASH_CELL: f32 = 1.0;
/// A body more than this far from where it was hashed makes the hash be built again.
const MAX_DRIFT: f32 = 0.25;

/// One character's body: feet, capsule, entity (0 the hero, then the enemies).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Member {
    pub feet: Vec3,
    pub radius: f32,
    pub half_height: f32,
    pub entity: u32,
    /// It blocks others and can be hit (not once dead).
    pub enabled: bool,
    /// Its slot is taken (false: removed, free for the next one).
    pub live: bool,
}

impl Member {
    fn height(&self) -> f32 {
        2.0 * (self.half_height + self.radius)
    }

    fn xz(&self) -> Vec2 {
        Vec2::new(self.feet.x, self.feet.z)
    }
}

/// Every character's body, and a spatial hash over them.
#[derive(Default)]
pub struct Crowd {
    members: Vec<Member>,
    hash: Hash,
    /// The largest radius in the table (how far the hash is searched).
    max_radius: f32,
    /// The bodies near the one moving (`gather`), reused by each query.
    close: Vec<(Vec2, f32, f32)>,
}

/// Adds `o` (slot `j`) to `close` when it may block `me` (slot `slot`, feet `f` at height `y`)
/// within `radius` (plus the two radii's excess over `me`'s and the largest) of `p`.
#[allow(clippy::too_many_arguments)] // the inner loop of `gather`, inlined
#[inline]
fn touching(
    close: &mut Vec<(Vec2, f32, f32)>,
    me: &Member,
    slot: u32,
    f: Vec2,
    y: f32,
    o: &Member,
    j: u32,
    p: Vec2,
    radius: f32,
) {
    if j == slot || !o.enabled || o.feet.y >= y + me.height() || y >= o.feet.y + o.height() {
        return;
    }
    let q = o.xz();
    if q.distance_squared(p) <= radius * radius {
        close.push((q, me.radius + o.radius, f.distance(q)));
    }
}

/// A uniform grid over the bodies' extent (HASH_CELL cells, coarser when they are spread
/// very far), each cell the members whose feet were in it when it was built: a counting sort
/// by cell, so a row of cells is one run of members (in table order within a cell).
#[derive(Default)]
struct Hash {
    cell: f32,
    /// The grid's first cell (x, z) and its size in cells.
    corner: (i32, i32),
    size: (i32, i32),
    /// Cell c holds `entries[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    entries: Vec<u32>,
    /// Where each member was when the hash was built.
    at: Vec<Vec2>,
    /// How far any member has gone from there since (searches reach this much farther).
    drift: f32,
    valid: bool,
}

/// Cells a hash holds at most (the bodies spread farther get coarser cells).
const MAX_HASH_CELLS: f32 = 65536.0;

impl Hash {
    fn cell_of(&self, p: Vec2) -> (i32, i32) {
        let c = ((p.x / self.cell).floor() as i32, (p.y / self.cell).floor() as i32);
        ((c.0 - self.corner.0).clamp(0, self.size.0 - 1), (c.1 - self.corner.1).clamp(0, self.size.1 - 1))
    }
}

impl Crowd {
    /// A body at `feet`; returns its slot (the lowest free one).
    pub fn add(&mut self, feet: Vec3, radius: f32, half_height: f32, entity: u32) -> u32 {
        let feet = if feet.is_finite() { feet } else { Vec3::ZERO };
        let m = Member { feet, radius, half_height, entity, enabled: true, live: true };
        self.hash.valid = false;
        self.max_radius = self.max_radius.max(radius);
        match self.members.iter().position(|m| !m.live) {
            Some(i) => {
                self.members[i] = m;
                i as u32
            }
            None => {
                self.members.push(m);
                self.members.len() as u32 - 1
            }
        }
    }

    pub fn remove(&mut self, slot: u32) {
        if let Some(m) = self.members.get_mut(slot as usize) {
            m.live = false;
            m.enabled = false;
            self.hash.valid = false;
        }
    }

    pub fn set_enabled(&mut self, slot: u32, enabled: bool) {
        if let Some(m) = self.members.get_mut(slot as usize).filter(|m| m.live) {
            m.enabled = enabled;
        }
    }

    pub fn member(&self, slot: u32) -> Option<&Member> {
        self.members.get(slot as usize).filter(|m| m.live)
    }

    /// Where `slot`'s body stands now.
    pub fn place(&mut self, slot: u32, feet: Vec3) {
        let Some(m) = self.members.get_mut(slot as usize) else { return };
        if !feet.is_finite() {
            return;
        }
        m.feet = feet;
        if let Some(at) = self.hash.at.get(slot as usize) {
            self.hash.drift = self.hash.drift.max(at.distance(Vec2::new(feet.x, feet.z)));
            if self.hash.drift > MAX_DRIFT {
                self.hash.valid = false;
            }
        }
    }

    fn build_hash(&mut self) {
        let h = &mut self.hash;
        let live = || self.members.iter().filter(|m| m.live);
        let (lo, hi) = live().fold((Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)), |(lo, hi), m| {
            (lo.min(m.xz()), hi.max(m.xz()))
        });
        let (lo, hi) = if lo.x <= hi.x { (lo, hi) } else { (Vec2::ZERO, Vec2::ZERO) };
        let area = ((hi.x - lo.x) / HASH_CELL + 1.0) * ((hi.y - lo.y) / HASH_CELL + 1.0);
        h.cell = HASH_CELL * (area / MAX_HASH_CELLS).sqrt().max(1.0);
        h.corner = ((lo.x / h.cell).floor() as i32, (lo.y / h.cell).floor() as i32);
        h.size = ((hi.x / h.cell).floor() as i32 - h.corner.0 + 1, (hi.y / h.cell).floor() as i32 - h.corner.1 + 1);
        let cells = h.size.0 as usize * h.size.1 as usize;
        h.start.clear();
        h.start.resize(cells + 1, 0);
        h.at.clear();
        h.at.extend(self.members.iter().map(Member::xz));
        let index = |h: &Hash, m: &Member| {
            let (x, z) = h.cell_of(m.xz());
            z as usize * h.size.0 as usize + x as usize
        };
        for m in live() {
            let c = index(h, m);
            h.start[c + 1] += 1;
        }
        for c in 0..cells {
            h.start[c + 1] += h.start[c];
        }
        h.entries.clear();
        h.entries.resize(h.start[cells] as usize, 0);
        let mut fill: Vec<u32> = h.start[..cells].to_vec();
        for (i, m) in self.members.iter().enumerate().filter(|(_, m)| m.live) {
            let c = index(h, m);
            h.entries[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        h.drift = 0.0;
        h.valid = true;
    }

    /// The bodies `slot`'s (at `from`'s height) may touch within `radius` of `p`, into
    /// `self.close`: each's place (x, z), the distance at which two touch, and how far it is
    /// from `from` now. In the hash's order (rows, then cells, then the table's).
    fn gather(&mut self, slot: u32, from: Vec3, p: Vec2, radius: f32) {
        if !self.hash.valid {
            self.build_hash();
        }
        self.close.clear();
        let me = self.members[slot as usize];
        let f = Vec2::new(from.x, from.z);
        let h = &self.hash;
        let r = radius + h.drift;
        // Bodies beyond the grid's edge were hashed into its edge cells: clamping finds them.
        let (x0, z0) = h.cell_of(p - Vec2::splat(r));
        let (x1, z1) = h.cell_of(p + Vec2::splat(r));
        let w = h.size.0 as usize;
        for z in z0 as usize..=z1 as usize {
            let run = h.start[z * w + x0 as usize] as usize..h.start[z * w + x1 as usize + 1] as usize;
            for &j in &h.entries[run] {
                touching(&mut self.close, &me, slot, f, from.y, &self.members[j as usize], j, p, radius);
            }
        }
    }

    /// Where `slot`'s body may go instead of `to` (x, z) from `from`, out of the others'
    /// bodies (those it overlaps in height): pushed out to touching, or, from an overlap it
    /// already had, no deeper and PUSH_OUT farther out.
    pub fn keep_apart(&mut self, slot: u32, from: Vec3, to: Vec2) -> Vec2 {
        let Some(me) = self.member(slot).copied() else { return to };
        if !me.enabled || !to.is_finite() {
            return to;
        }
        let (f, mut t) = (Vec2::new(from.x, from.z), to);
        // Every body the passes below may push it into: within a step of the way.
        self.gather(slot, from, t, me.radius + self.max_radius + f.distance(t) + PUSH_OUT);
        for _pass in 0..4 {
            let mut pushed = false;
            for &(q, reach, before) in &self.close {
                let v = t - q;
                let d2 = v.length_squared();
                if d2 >= reach * reach {
                    continue;
                }
                let need = reach.min(before + PUSH_OUT);
                let d = d2.sqrt();
                if d >= need {
                    continue;
                }
                let n = if d > 1e-5 {
                    v / d
                } else if before > 1e-5 {
                    (f - q) / before
                } else {
                    // Exactly on top of each other: apart along a direction of its own.
                    Vec2::from_angle(slot as f32 * 2.399_963)
                };
                t = q + n * need;
                pushed = true;
            }
            if !pushed {
                return t;
            }
        }
        // Pushed out of one into another, still: the move goes only as far as it gets without
        // going deeper into anyone (staying put always does).
        for k in [1.0, 0.5, 0.25] {
            let part = f + (t - f) * k;
            if !self.deeper_close(part) {
                return part;
            }
        }
        f
    }

    /// Whether `slot`'s body at `t` (x, z), come from `from`, is deeper in another body than
    /// it was at `from` (and overlaps it): a move the walls changed after `keep_apart`.
    pub fn deeper(&mut self, slot: u32, from: Vec3, t: Vec2) -> bool {
        let Some(me) = self.member(slot).copied() else { return false };
        self.gather(slot, from, t, me.radius + self.max_radius);
        self.deeper_close(t)
    }

    /// `deeper` among the bodies `gather` found.
    fn deeper_close(&self, t: Vec2) -> bool {
        self.close.iter().any(|&(q, reach, before)| t.distance(q) < reach.min(before) - 1e-6)
    }

    /// The entities whose hurt boxes (bodies grown by HURT_MARGIN) a ball at `centre`
    /// touches, `except`'s own left out; sorted.
    pub fn hurt_in_ball(&self, centre: Vec3, radius: f32, except: u32) -> Vec<u32> {
        let mut hit: Vec<u32> = self
            .members
            .iter()
            .enumerate()
            .filter(|(i, m)| *i as u32 != except && m.live && m.enabled)
            .filter(|(_, m)| {
                let half = m.half_height + HURT_MARGIN * 0.5;
                let mid = m.feet.y + m.half_height + m.radius;
                let y = centre.y.clamp(mid - half, mid + half);
                let reach = radius + m.radius + HURT_MARGIN;
                centre.distance_squared(Vec3::new(m.feet.x, y, m.feet.z)) <= reach * reach
            })
            .map(|(_, m)| m.entity)
            .collect();
        hit.sort_unstable();
        hit.dedup();
        hit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crowd_pressing_on_one_body_rings_it_and_overlaps_nothing() {
        let mut crowd = Crowd::default();
        let hero = crowd.add(Vec3::ZERO, 0.35, 0.55, 0);
        // Forty-one on a square around it (none on it), all walking at it.
        let mut at: Vec<Vec3> = (0..49)
            .filter(|i| !(16..=32).contains(i) || ![3, 4, 5].contains(&(i % 7)))
            .map(|i| Vec3::new(-6.0 + (i % 7) as f32 * 2.0, 0.0, -6.0 + (i / 7) as f32 * 2.0))
            .collect();
        let slots: Vec<u32> = at.iter().enumerate().map(|(i, p)| crowd.add(*p, 0.38, 0.54, i as u32 + 1)).collect();
        for _ in 0..600 {
            for (s, p) in slots.iter().zip(at.iter_mut()) {
                let to = Vec2::new(p.x, p.z) + (-Vec2::new(p.x, p.z)).clamp_length_max(3.2 / 60.0);
                let t = crowd.keep_apart(*s, *p, to);
                *p = Vec3::new(t.x, 0.0, t.y);
                crowd.place(*s, *p);
            }
        }
        let hero_at = crowd.member(hero).unwrap().feet;
        assert_eq!(hero_at, Vec3::ZERO, "nobody pushed the hero");
        let mut worst: f32 = 0.0;
        for (i, p) in at.iter().enumerate() {
            worst = worst.max(0.73 - p.distance(hero_at));
            for q in &at[i + 1..] {
                worst = worst.max(0.76 - p.distance(*q));
            }
        }
        assert!(worst < 0.02, "bodies overlap by {worst} m");
        // A ring: the nearest touch it all around (no gap of half a turn), the others behind.
        let mut around: Vec<f32> = at.iter().filter(|p| p.length() < 0.75).map(|p| p.z.atan2(p.x)).collect();
        around.sort_by(f32::total_cmp);
        assert!(around.len() >= 4, "{} touch the hero", around.len());
        let gaps = around
            .windows(2)
            .map(|w| w[1] - w[0])
            .chain([around[0] + std::f32::consts::TAU - around[around.len() - 1]]);
        assert!(gaps.fold(0.0, f32::max) < 2.0, "{around:?}");
        // Apart when they start on top of each other, and at most PUSH_OUT a tick.
        let mut c = Crowd::default();
        let (a, b) = (c.add(Vec3::ZERO, 0.4, 0.5, 1), c.add(Vec3::new(0.1, 0.0, 0.0), 0.4, 0.5, 2));
        let t = c.keep_apart(a, Vec3::ZERO, Vec2::ZERO);
        assert!((t.distance(Vec2::new(0.1, 0.0)) - (0.1 + PUSH_OUT)).abs() < 1e-5, "{t}");
        // Not at different heights (one over the other's head).
        c.place(b, Vec3::new(0.1, 3.0, 0.0));
        assert_eq!(c.keep_apart(a, Vec3::ZERO, Vec2::ZERO), Vec2::ZERO);
    }

    #[test]
    fn hurt_boxes_are_the_bodies_grown_and_leave_out_the_attacker_and_the_dead() {
        let mut c = Crowd::default();
        let a = c.add(Vec3::ZERO, 0.35, 0.55, 0);
        let b = c.add(Vec3::new(2.0, 0.0, 0.0), 0.38, 0.54, 7);
        let _far = c.add(Vec3::new(9.0, 0.0, 0.0), 0.38, 0.54, 8);
        // Reach: ball radius + body radius + the margin, to the capsule's axis.
        let at = |x: f32| c.hurt_in_ball(Vec3::new(x, 1.0, 0.0), 0.5, a);
        assert_eq!(at(2.0 - 0.5 - 0.38 - HURT_MARGIN + 0.01), vec![7]);
        assert!(at(2.0 - 0.5 - 0.38 - HURT_MARGIN - 0.01).is_empty());
        assert_eq!(c.hurt_in_ball(Vec3::new(1.0, 1.0, 0.0), 1.2, b), vec![0], "its own left out");
        // Over its head: the hurt capsule's axis ends half the margin over the body's.
        let axis_top = 2.0 * 0.54 + 0.38 + HURT_MARGIN * 0.5;
        let over = 0.5 + 0.38 + HURT_MARGIN;
        assert_eq!(c.hurt_in_ball(Vec3::new(2.0, axis_top + over - 0.01, 0.0), 0.5, a), vec![7]);
        assert!(c.hurt_in_ball(Vec3::new(2.0, axis_top + over + 0.01, 0.0), 0.5, a).is_empty());
        c.set_enabled(b, false);
        assert!(c.hurt_in_ball(Vec3::new(2.0, 1.0, 0.0), 0.5, a).is_empty(), "the dead are not hit");
        c.remove(b);
        assert_eq!(c.add(Vec3::ZERO, 0.3, 0.5, 9), b, "a free slot is reused");
    }
}
