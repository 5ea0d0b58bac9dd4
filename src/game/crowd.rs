//! The characters' bodies outside the physics engine: every character (the hero and each
//! enemy) is an upright capsule in one table, and what a hundred of them need each tick is
//! answered here in a few microseconds instead of by a hundred character controllers and a
//! broad phase of a hundred moving colliders (docs/perf.md, "The crowd's movement"):
//!
//! - **Walking on the navigation grid** (`walk`): an enemy moves over the level's grid
//!   (`nav.rs`, built for its radius) instead of shape-casting against the level. The grid's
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
//! iteration, no clocks.

use glam::{Vec2, Vec3};

use super::nav::{LevelShape, NavGrid, CELL, MAX_STEP};

/// A hurt box is the body grown by this much around (and half of it above and below).
pub const HURT_MARGIN: f32 = 0.1;
/// How far apart two overlapping bodies come a tick at most (metres).
pub const PUSH_OUT: f32 = 0.03;
/// The longest step one walk takes at a time (metres; under half a cell, so a step never
/// skips a cell).
const SUBSTEP: f32 = 0.2;
/// The farthest one walk goes (metres): longer moves are cut there.
const MAX_WALK: f32 = 3.2;
/// A body whose feet are farther than this from its cell's floor is off the grid (another
/// floor over the same cell, or in the air).
pub const OFF_FLOOR: f32 = MAX_STEP + 0.3;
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

/// What a walk stands on: the navigation grid for the body's size, the level's shape, the
/// gates now, and the grid's footing (`Footing`).
pub struct Ground<'a> {
    pub grid: &'a NavGrid,
    pub shape: &'a LevelShape,
    pub gates_closed: &'a [bool],
    pub footing: &'a mut Footing,
}

/// Per cell of a grid, the height a body standing at the cell's centre stands at: its
/// floor, or the top of anything lower than a step its feet's disc overlaps there (a
/// pillar's plinth, a stair's next tread), as the character controller would step up onto
/// it. The grid's clearance starts a step over the floor, so without it a body would stand
/// in such things to the shins. Found when first stood on (17 rays down), then kept.
#[derive(Default)]
pub struct Footing {
    size: (u32, u32),
    radius: f32,
    /// NaN: not found yet.
    height: Vec<f32>,
}

impl Footing {
    /// For `grid` (nothing found yet).
    pub fn new(grid: &NavGrid) -> Footing {
        let mut f = Footing::default();
        f.reset(grid);
        f
    }

    fn reset(&mut self, grid: &NavGrid) {
        let (w, d) = grid.size();
        (self.size, self.radius) = ((w, d), grid.radius);
        self.height = vec![f32::NAN; w as usize * d as usize];
    }

    /// Whether it is for `grid`.
    pub fn is_for(&self, grid: &NavGrid) -> bool {
        self.size == grid.size() && self.radius == grid.radius
    }

    /// The footing of cell (x, z) (whose floor is `floor`) on `grid`.
    fn at(&mut self, grid: &NavGrid, shape: &LevelShape, x: i64, z: i64, floor: f32) -> f32 {
        if !self.is_for(grid) {
            self.reset(grid);
        }
        let i = z as usize * self.size.0 as usize + x as usize;
        let Some(&known) = self.height.get(i) else { return floor };
        if !known.is_nan() {
            return known;
        }
        let c = grid.cell_centre(x, z);
        let top = floor + MAX_STEP + 0.02;
        let mut y = floor;
        for k in 0..17 {
            // The centre, and eight points on each of two rings (half the radius, nine tenths).
            let ring = if k > 8 { 0.9 } else { 0.45 };
            let p = if k == 0 {
                c
            } else {
                c + Vec2::from_angle(k as f32 * std::f32::consts::FRAC_PI_4) * grid.radius * ring
            };
            if let Some(h) = shape.surface_below(Vec3::new(p.x, top, p.y), MAX_STEP + 0.1) {
                y = y.max(h.min(floor + MAX_STEP));
            }
        }
        self.height[i] = y;
        y
    }
}

/// Where a body standing at `from` on `ground` gets to walking towards `to` (x, z), its feet
/// on the footing there: in steps of at most SUBSTEP, each into a cell it may enter (open, no
/// closed gate, within a step of its floor; a diagonal only with both sides open) and then
/// onto the part of its cell a body may stand on, sliding along what it may not enter.
/// None when `from` is off the grid (outside it, over no floor, or not near the floor).
pub fn walk(ground: &mut Ground, from: Vec3, to: Vec2) -> Option<Vec3> {
    let grid = ground.grid;
    let (mut cx, mut cz) = grid.cell_at(from)?;
    // Its own cell's floor ignores gates: one that closed on it lets it out.
    let mut floor = grid.floor_of(cx, cz, None)?;
    if (floor - from.y).abs() > OFF_FLOOR || !to.is_finite() {
        return None;
    }
    let mut p = Vec2::new(from.x, from.z);
    let mut way = to - p;
    let len = way.length();
    if len > MAX_WALK {
        way *= MAX_WALK / len;
    }
    let n = ((len.min(MAX_WALK) / SUBSTEP).ceil() as usize).max(1);
    let step = way / n as f32;
    for _ in 0..n {
        let raw = p + step;
        if let Some((rx, rz)) = grid.cell_at(Vec3::new(raw.x, from.y, raw.y)) {
            if (rx, rz) != (cx, cz) {
                if let Some(f) = enter(grid, ground.gates_closed, (cx, cz), floor, (rx, rz)) {
                    (cx, cz, floor) = (rx, rz, f);
                }
            }
        }
        p = settle(grid, ground.gates_closed, (cx, cz), floor, raw);
    }
    Some(Vec3::new(p.x, stand(ground, (cx, cz), floor, p), p.y))
}

/// How far `nearest_standable` looks (metres).
const BACK_REACH: f32 = 4.0;

/// The centre of the cell nearest `p` (within BACK_REACH, gates taken as open) whose floor a
/// body at `p`'s height stands on, on its floor: where a body off the grid goes back to.
pub fn nearest_standable(grid: &NavGrid, p: Vec3) -> Option<Vec3> {
    if !p.is_finite() {
        return None;
    }
    let reach = (BACK_REACH / CELL).ceil() as i64;
    let centre = grid.cell_centre(0, 0);
    let (cx, cz) = (((p.x - centre.x) / CELL).round() as i64, ((p.z - centre.y) / CELL).round() as i64);
    let mut best: Option<(f32, Vec3)> = None;
    for z in cz - reach..=cz + reach {
        for x in cx - reach..=cx + reach {
            let Some(floor) = grid.floor_of(x, z, None).filter(|f| (f - p.y).abs() <= OFF_FLOOR) else { continue };
            let c = grid.cell_centre(x, z);
            let d = c.distance_squared(Vec2::new(p.x, p.z));
            if d <= BACK_REACH * BACK_REACH && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, Vec3::new(c.x, floor, c.y)));
            }
        }
    }
    best.map(|(_, c)| c)
}

/// The floor of cell (x, z) when a body on `floor` may step onto it now.
fn step_to(grid: &NavGrid, gates_closed: &[bool], floor: f32, x: i64, z: i64) -> Option<f32> {
    grid.floor_of(x, z, Some(gates_closed)).filter(|f| (f - floor).abs() <= MAX_STEP)
}

/// The floor of neighbour `b` when a body in `a` (on `floor`) may go into it.
fn enter(grid: &NavGrid, gates_closed: &[bool], a: (i64, i64), floor: f32, b: (i64, i64)) -> Option<f32> {
    let (dx, dz) = (b.0 - a.0, b.1 - a.1);
    if dx.abs() > 1 || dz.abs() > 1 {
        return None;
    }
    let fb = step_to(grid, gates_closed, floor, b.0, b.1)?;
    if dx != 0 && dz != 0 {
        let fx = step_to(grid, gates_closed, floor, a.0 + dx, a.1)?;
        let fz = step_to(grid, gates_closed, floor, a.0, a.1 + dz)?;
        if (fb - fx).abs() > MAX_STEP || (fb - fz).abs() > MAX_STEP {
            return None;
        }
    }
    Some(fb)
}

/// The quarter of cell `c` (on `floor`) towards `p`: its signs, and the floors of the
/// neighbours that way a body may step onto (along x, along z, and the diagonal, which
/// needs both sides and to be within a step of them).
type Quarter = ((i64, i64), Option<f32>, Option<f32>, Option<f32>);

fn quarter(grid: &NavGrid, gates_closed: &[bool], c: (i64, i64), floor: f32, u: Vec2) -> Quarter {
    let (sx, sz) = (if u.x >= 0.0 { 1 } else { -1 }, if u.y >= 0.0 { 1 } else { -1 });
    let fx = step_to(grid, gates_closed, floor, c.0 + sx, c.1);
    let fz = step_to(grid, gates_closed, floor, c.0, c.1 + sz);
    let diagonal = match (fx, fz) {
        (Some(x), Some(z)) => step_to(grid, gates_closed, floor, c.0 + sx, c.1 + sz)
            .filter(|d| (d - x).abs() <= MAX_STEP && (d - z).abs() <= MAX_STEP),
        _ => None,
    };
    ((sx, sz), fx, fz, diagonal)
}

/// `raw` (x, z) moved onto the part of cell `c` (on `floor`) a body may stand on, in the
/// quarter of the cell towards `raw`. Towards a neighbour it may enter it may go to the
/// cell's edge, towards one it may not only to the centre line; towards a corner whose
/// diagonal cell it may not enter, no farther than half a cell (|a| + |b| <= 1/2, in cells: a
/// body there clears the corner the diagonal's centre was too near).
fn settle(grid: &NavGrid, gates_closed: &[bool], c: (i64, i64), floor: f32, raw: Vec2) -> Vec2 {
    let centre = grid.cell_centre(c.0, c.1);
    let u = (raw - centre) / CELL;
    let ((sx, sz), fx, fz, diagonal) = quarter(grid, gates_closed, c, floor, u);
    let mut a = if fx.is_some() { u.x.abs().min(0.5) } else { 0.0 };
    let mut b = if fz.is_some() { u.y.abs().min(0.5) } else { 0.0 };
    if diagonal.is_none() && a + b > 0.5 {
        // The nearest point of the segment a + b = 1/2.
        a = ((a - b + 0.5) * 0.5).clamp(0.0, 0.5);
        b = 0.5 - a;
    }
    centre + Vec2::new(sx as f32 * a, sz as f32 * b) * CELL
}

/// The height a body at `p` in cell `c` (on `floor`) stands at: bilinear between the
/// footings of the cell and its neighbours towards `p` (a stair is a ramp; a missing
/// diagonal is the plane through the other three).
fn stand(ground: &mut Ground, c: (i64, i64), floor: f32, p: Vec2) -> f32 {
    let grid = ground.grid;
    let u = (p - grid.cell_centre(c.0, c.1)) / CELL;
    let ((sx, sz), fx, fz, diagonal) = quarter(grid, ground.gates_closed, c, floor, u);
    let (a, b) = (u.x.abs().min(0.5), u.y.abs().min(0.5));
    let mut at = |x: i64, z: i64, f: Option<f32>| f.map(|f| ground.footing.at(grid, ground.shape, x, z, f));
    let h0 = at(c.0, c.1, Some(floor)).unwrap_or(floor);
    let hx = at(c.0 + sx, c.1, fx).unwrap_or(h0);
    let hz = at(c.0, c.1 + sz, fz).unwrap_or(h0);
    let hd = at(c.0 + sx, c.1 + sz, diagonal).unwrap_or(hx + hz - h0);
    h0 * (1.0 - a) * (1.0 - b) + hx * a * (1.0 - b) + hz * (1.0 - a) * b + hd * a * b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::nav::LevelShape;

    /// Boxes' triangles, for a LevelShape.
    fn boxes(list: &[(Vec3, Vec3)], gates: Vec<(Vec3, Vec3)>) -> LevelShape {
        let mut v = Vec::new();
        let mut t = Vec::new();
        for (lo, hi) in list {
            let b = v.len() as u32;
            for k in 0..8 {
                v.push(Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                ));
            }
            for f in [
                [0, 2, 1],
                [1, 2, 3],
                [4, 5, 6],
                [5, 7, 6],
                [0, 1, 4],
                [1, 5, 4],
                [2, 6, 3],
                [3, 6, 7],
                [0, 4, 2],
                [2, 4, 6],
                [1, 3, 5],
                [3, 7, 5],
            ] {
                t.push([b + f[0], b + f[1], b + f[2]]);
            }
        }
        LevelShape::new(v, t, gates).unwrap()
    }

    /// A 20 x 20 m floor; a pillar (1.2 m square) at the origin; a wall across z = 6 with a
    /// gap (a gate's place) at x in [6, 8]; three 0.25 m steps (0.5 m treads) up to a 0.75 m
    /// platform at x in [-9, -6], z in [-9, -3] (the steps on its +x side); a 0.6 m bench at
    /// x in [2, 4], z in [-8, -6]; a kerb 0.3 m high and 0.15 m wide at x in [4.3, 4.45], z in
    /// [-2, 2] (between the cells' centres: the grid does not see it).
    fn room() -> LevelShape {
        let mut list = vec![
            (Vec3::new(-10.0, -0.5, -10.0), Vec3::new(10.0, 0.0, 10.0)),
            (Vec3::new(-0.6, 0.0, -0.6), Vec3::new(0.6, 4.0, 0.6)),
            (Vec3::new(-10.0, 0.0, 5.5), Vec3::new(6.0, 4.0, 6.5)),
            (Vec3::new(8.0, 0.0, 5.5), Vec3::new(10.0, 4.0, 6.5)),
            (Vec3::new(-9.0, 0.0, -9.0), Vec3::new(-6.0, 0.75, -3.0)),
            (Vec3::new(2.0, 0.0, -8.0), Vec3::new(4.0, 0.6, -6.0)),
            (Vec3::new(4.3, 0.0, -2.0), Vec3::new(4.45, 0.3, 2.0)),
        ];
        for k in 0..3 {
            let x = -6.0 + 0.5 * (3 - k) as f32;
            list.push((Vec3::new(-6.0, 0.0, -9.0), Vec3::new(x, 0.25 * (k + 1) as f32, -3.0)));
        }
        boxes(&list, vec![(Vec3::new(7.0, 1.5, 6.0), Vec3::new(1.0, 1.5, 0.5))])
    }

    fn grid(shape: &LevelShape) -> NavGrid {
        NavGrid::build(shape, &[Vec3::new(-5.0, 0.0, 0.0)], 0.4)
    }

    /// Walks from `from` towards `to` at 4 m/s for `ticks`, returning every place.
    fn stroll(g: &NavGrid, shape: &LevelShape, gates: &[bool], from: Vec3, to: Vec3, ticks: usize) -> Vec<Vec3> {
        let mut footing = Footing::new(g);
        let mut ground = Ground { grid: g, shape, gates_closed: gates, footing: &mut footing };
        let mut p = from;
        let mut out = Vec::new();
        for _ in 0..ticks {
            let d = Vec2::new(to.x - p.x, to.z - p.z);
            let step = d.clamp_length_max(4.0 / 60.0);
            p = walk(&mut ground, p, Vec2::new(p.x, p.z) + step).expect("on the grid");
            out.push(p);
        }
        out
    }

    /// How far `p` (x, z) is from the box's footprint.
    fn clearance(p: Vec3, lo: Vec2, hi: Vec2) -> f32 {
        let q = Vec2::new(p.x, p.z).clamp(lo, hi);
        q.distance(Vec2::new(p.x, p.z))
    }

    #[test]
    fn a_walk_slides_round_the_pillar_and_along_walls_never_into_them() {
        let shape = room();
        let g = grid(&shape);
        // At a slant past the pillar's face: it slides along the face and gets past.
        let path = stroll(&g, &shape, &[false], Vec3::new(0.3, 0.0, -5.0), Vec3::new(2.0, 0.0, 4.0), 400);
        for p in &path {
            assert!(clearance(*p, Vec2::splat(-0.6), Vec2::splat(0.6)) >= 0.38, "{p} is in the pillar");
            assert!(p.z < 5.5 - 0.38, "{p} is in the wall");
            assert!(p.y.abs() < 1e-4, "{p}: the floor is flat here");
        }
        assert!(path.last().unwrap().z > 3.5, "it got round: {}", path.last().unwrap());
        // Head on at the face it stops there, as against a wall.
        let path = stroll(&g, &shape, &[false], Vec3::new(0.25, 0.0, -5.0), Vec3::new(0.25, 0.0, 4.0), 400);
        assert!((path.last().unwrap().z + 1.0).abs() < 0.5, "{}", path.last().unwrap());
        // Into the wall at a slant: it slides along it, at least the body's radius off it.
        let path = stroll(&g, &shape, &[false], Vec3::new(-4.0, 0.0, 3.0), Vec3::new(0.0, 0.0, 9.0), 300);
        assert!(path.iter().all(|p| p.z <= 5.5 - 0.38), "{:?}", path.iter().map(|p| p.z).fold(0.0, f32::max));
        assert!(path.last().unwrap().x > -1.0, "it slid along the wall: {}", path.last().unwrap());
    }

    #[test]
    fn a_walk_climbs_steps_not_benches_and_keeps_out_of_closed_gates() {
        let shape = room();
        let g = grid(&shape);
        // Up the steps onto the platform: the feet follow the floor.
        let path = stroll(&g, &shape, &[false], Vec3::new(-3.0, 0.0, -6.0), Vec3::new(-8.0, 0.75, -6.0), 200);
        let end = *path.last().unwrap();
        assert!(end.x < -7.5 && (end.y - 0.75).abs() < 0.02, "on the platform: {end}");
        assert!(path.windows(2).all(|w| (w[1].y - w[0].y).abs() < 0.2), "no jump in the feet's height");
        // Over the kerb: the feet step up onto it while the body's disc is over it.
        let path = stroll(&g, &shape, &[false], Vec3::new(2.5, 0.0, 0.0), Vec3::new(6.5, 0.0, 0.0), 100);
        assert!((path.last().unwrap().x - 6.5).abs() < 1e-3, "{}", path.last().unwrap());
        for p in &path {
            // The capsule's round bottom over the kerb's edge (x from it) is this high.
            let d = (4.3 - p.x).max(p.x - 4.45).max(0.0);
            if d < 0.38 {
                let bottom = p.y + 0.38 - (0.38f32 * 0.38 - d * d).sqrt();
                assert!(bottom > 0.3 - 0.05, "{p}: {:.3} m in the kerb", 0.3 - bottom);
            }
            assert!(p.y <= 0.3 + 1e-4 && (p.x > 3.7 && p.x < 5.3 || p.y < 1e-4), "{p}");
        }
        // Onto the bench: no (0.6 m is more than a step); it stops at its edge.
        let path = stroll(&g, &shape, &[false], Vec3::new(3.0, 0.0, -3.0), Vec3::new(3.0, 0.0, -7.0), 200);
        assert!(path.iter().all(|p| p.z > -6.0 + 0.38 && p.y.abs() < 1e-4), "{}", path.last().unwrap());
        // Through the gap: only while its gate is open.
        let (a, b) = (Vec3::new(7.0, 0.0, 3.0), Vec3::new(7.0, 0.0, 9.0));
        assert!(stroll(&g, &shape, &[false], a, b, 200).last().unwrap().z > 8.5);
        let shut = stroll(&g, &shape, &[true], a, b, 200);
        assert!(shut.iter().all(|p| p.z < 5.5 - 0.38), "{}", shut.last().unwrap());
        // Inside the pillar (a spawn there): the nearest cell it can stand in is beside it.
        let out = nearest_standable(&g, Vec3::new(0.2, 0.0, 0.1)).expect("a cell near");
        assert!(clearance(out, Vec2::splat(-0.6), Vec2::splat(0.6)) >= 0.4 && out.y == 0.0, "{out}");
        assert!(out.x.abs().max(out.z.abs()) < 1.3, "{out}: the nearest");
        assert!(nearest_standable(&g, Vec3::new(0.2, 3.0, 0.1)).is_none(), "not from high over the floor");
        // Off the grid: outside it, or far over its floor.
        let mut footing = Footing::new(&g);
        let mut ground = Ground { grid: &g, shape: &shape, gates_closed: &[false], footing: &mut footing };
        assert!(walk(&mut ground, Vec3::new(50.0, 0.0, 0.0), Vec2::ZERO).is_none());
        assert!(walk(&mut ground, Vec3::new(-5.0, 3.0, 0.0), Vec2::ZERO).is_none());
        assert!(walk(&mut ground, Vec3::NAN, Vec2::ZERO).is_none());
        assert!(walk(&mut ground, Vec3::new(-5.0, 0.0, 0.0), Vec2::NAN).is_none());
    }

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
