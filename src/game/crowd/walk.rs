//! Walking on the navigation grid: a body's move in steps into the cells it may enter, onto
//! the part of its cell it may stand on (sliding along what it may not enter), its feet on
//! the footing there; and the nearest cell a body off the grid goes back to.

use glam::{Vec2, Vec3};

use crate::game::nav::{LevelShape, NavGrid, CELL, MAX_STEP};

/// The longest step one walk takes at a time (metres; under half a cell, so a step never
/// skips a cell).
const SUBSTEP: f32 = 0.2;
/// The farthest one walk goes (metres): longer moves are cut there.
const MAX_WALK: f32 = 3.2;
/// A body whose feet are farther than this from its cell's floor is off the grid (another
/// floor over the same cell, or in the air).
pub const OFF_FLOOR: f32 = MAX_STEP + 0.3;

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
    use crate::game::nav::test_shapes::boxes;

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
}
