//! The shadow cache's bookkeeping on the CPU (`shadow_cache=on`): which casters are static,
//! when the cached map of the static ones must be drawn again, and which texels of the
//! frame's map the moving casters touch.
//!
//! The static casters' depth (and VSM moments, and their blur) live in cache targets drawn
//! only when the sun's fitted projection, the set of static casters (one moved, was hidden,
//! or came to rest) or the targets themselves (resize, reload) change. The frame's map is
//! persistent too: each frame the rectangle the moving casters were drawn into last frame is
//! copied back from the cache, and this frame's moving casters are drawn over it inside their
//! own rectangle (a scissor); the blur is redone only where its result can differ from the
//! blurred cache. Depth testing keeps the nearest caster whatever the order, so the frame's
//! map holds the same texels as drawing every caster (`shadow_cache=off`), except where a
//! moving and a static caster give exactly the same depth at a texel: the first drawn keeps
//! its VSM moments (their slope term), and the cache draws the static ones first.

use glam::{Mat4, Vec3};
use serde::Serialize;

use super::scene_gpu::GpuDraw;
use crate::scene::Scene;

/// Frames a draw counts as moving after its transform last changed: a gate that swings for
/// a second is drawn each frame meanwhile, and the cache is drawn again once after it rests
/// rather than every frame it moves.
pub const MOVING_FRAMES: u64 = 30;

/// Texels added around a caster's projected bounds: the GPU transforms the vertices with
/// other rounding than the CPU's corners.
const MARGIN: u32 = 2;

/// A rectangle of map texels, `[x0, x1) x [y0, y1)`, never empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct TexelRect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl TexelRect {
    pub fn full(size: u32) -> TexelRect {
        TexelRect { x0: 0, y0: 0, x1: size, y1: size }
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    pub fn union(self, o: TexelRect) -> TexelRect {
        TexelRect { x0: self.x0.min(o.x0), y0: self.y0.min(o.y0), x1: self.x1.max(o.x1), y1: self.y1.max(o.y1) }
    }

    /// Grown by `dx`, `dy` texels each side, within a map of `size`.
    pub fn dilate(self, dx: u32, dy: u32, size: u32) -> TexelRect {
        TexelRect {
            x0: self.x0.saturating_sub(dx),
            y0: self.y0.saturating_sub(dy),
            x1: self.x1.saturating_add(dx).min(size),
            y1: self.y1.saturating_add(dy).min(size),
        }
    }

    /// The texels a continuous box of map coordinates (x, y in texels) may cover, with the
    /// margin, inside a map of `size`; None when it misses the map.
    pub fn covering(lo: [f32; 2], hi: [f32; 2], size: u32) -> Option<TexelRect> {
        if !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite()) {
            return Some(TexelRect::full(size));
        }
        let s = size as f32;
        let lo_t = |v: f32| (v.floor().clamp(0.0, s) as u32).saturating_sub(MARGIN);
        let hi_t = |v: f32| ((v.ceil().clamp(0.0, s) as u32).saturating_add(MARGIN)).min(size);
        let r = TexelRect { x0: lo_t(lo[0]), y0: lo_t(lo[1]), x1: hi_t(hi[0]), y1: hi_t(hi[1]) };
        (r.x1 > r.x0 && r.y1 > r.y0 && hi[0] >= 0.0 && hi[1] >= 0.0 && lo[0] <= s && lo[1] <= s).then_some(r)
    }
}

/// What the shadow passes record this frame with the cache on (`FrameData::shadow_cache`).
#[derive(Clone, Debug, Default)]
pub struct ShadowFrame {
    /// The static casters are drawn into the cache (and, for VSM, its moments blurred whole).
    pub redraw: bool,
    /// Per GPU draw: drawn into the cache (on a redraw), and drawn over the frame's map.
    pub static_draws: Vec<bool>,
    pub dynamic_draws: Vec<bool>,
    /// The frame map's texels copied back from the cache (depth, and moments).
    pub restore: Option<TexelRect>,
    /// The blurred moments' texels copied back from the blurred cache.
    pub restore_blurred: Option<TexelRect>,
    /// Where this frame's moving casters are drawn (their bounds); None: none is drawn.
    pub scissor: Option<TexelRect>,
    /// What the horizontal and the vertical blur passes write.
    pub blur_h: Option<TexelRect>,
    pub blur_v: Option<TexelRect>,
}

/// `shadow_cache` in `--stats-json` (docs/stats.md).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ShadowCacheStats {
    /// Frames counted (every frame drawn with the cache on).
    pub frames: u64,
    /// Frames that drew the static casters into the cache; the rest drew only moving ones.
    pub redraws: u64,
    /// Of the last frame: whether it redrew the cache, and why ("first", "fit", "casters",
    /// "targets"), or null.
    pub last_redraw_reason: Option<&'static str>,
    /// Casters of the last frame: in the cache, and drawn over it (moving ones).
    pub static_casters: u64,
    pub dynamic_casters: u64,
    /// Texels of the last frame: the moving casters' rectangle, those copied back from the
    /// cache (both maps), and those blurred (both directions).
    pub dirty_texels: u64,
    pub restored_texels: u64,
    pub blurred_texels: u64,
}

/// Bounds of a skinned draw's vertices, per joint of its skin: (joint, bind-space box of
/// the vertices it weighs). A skinned vertex is a convex combination of its joints'
/// transforms of it, so it lies inside the union of the joints' transformed boxes.
type SkinBoxes = Vec<(u32, Vec3, Vec3)>;

pub struct ShadowCache {
    size: u32,
    /// The VSM blur's radius, when the moments are blurred.
    blur_radius: Option<u32>,
    /// The projection the cache was drawn with (bits), and the casters it holds.
    key: Option<[u32; 16]>,
    cached: Vec<bool>,
    /// The targets' identity the cache was drawn into (their images).
    targets: u64,
    invalid: bool,
    /// Per GPU draw: the model matrix seen last frame, and when it last changed.
    models: Vec<[u32; 16]>,
    moved_at: Vec<Option<u64>>,
    /// Skinned, or carried by a rig: moving whenever its rig is animated.
    always_moving: Vec<bool>,
    /// Per GPU draw: its mesh's bounds (any draw), its skin's boxes (skinned draws; None
    /// inside when a weight is negative: unbounded), each morph target's largest
    /// displacement per axis.
    mesh_bounds: Vec<Option<(Vec3, Vec3)>>,
    skin_boxes: Vec<Option<SkinBoxes>>,
    morph_extent: Vec<Vec<Vec3>>,
    frame: u64,
    /// Last frame's moving-caster rectangle and its blurred rectangle.
    drawn: Option<TexelRect>,
    blurred: Option<TexelRect>,
    pub stats: ShadowCacheStats,
    pub plan: ShadowFrame,
}

fn bits(m: &[f32; 16]) -> [u32; 16] {
    m.map(f32::to_bits)
}

impl ShadowCache {
    /// For `scene`'s GPU draws `draws`, a map of `size` texels, VSM moments blurred by
    /// `blur_radius` (None: no blur).
    pub fn new(scene: &Scene, draws: &[GpuDraw], size: u32, blur_radius: Option<u32>) -> ShadowCache {
        let n = draws.len();
        let mut mesh_bounds = Vec::with_capacity(n);
        let mut skin_boxes = Vec::with_capacity(n);
        let mut morph_extent = Vec::with_capacity(n);
        let mut always_moving = Vec::with_capacity(n);
        for d in draws {
            let sd = scene.draws.get(d.scene_draw);
            let mesh = sd.and_then(|sd| scene.meshes.get(sd.mesh));
            always_moving.push(d.skinned.is_some() || sd.is_none_or(|sd| sd.anim.is_some()));
            mesh_bounds.push(mesh.and_then(|m| m.bounds()));
            morph_extent.push(
                mesh.map(|m| {
                    m.morph_targets
                        .iter()
                        .take((d.push.skin[3] & 0xff) as usize)
                        .map(|t| t.positions.iter().fold(Vec3::ZERO, |e, p| e.max(Vec3::from_array(*p).abs())))
                        .collect()
                })
                .unwrap_or_default(),
            );
            skin_boxes.push(match (d.skinned, mesh) {
                (Some(_), Some(m)) => skin_boxes_of(m),
                _ => None,
            });
        }
        ShadowCache {
            size,
            blur_radius,
            key: None,
            cached: Vec::new(),
            targets: 0,
            invalid: true,
            models: draws.iter().map(|d| bits(&d.push.model)).collect(),
            moved_at: vec![None; n],
            always_moving,
            mesh_bounds,
            skin_boxes,
            morph_extent,
            frame: 0,
            drawn: None,
            blurred: None,
            stats: ShadowCacheStats::default(),
            plan: ShadowFrame::default(),
        }
    }

    /// The cache's targets were made again (resize) or its passes' pipelines (hot reload):
    /// the next frame draws it again.
    pub fn invalidate(&mut self) {
        self.invalid = true;
    }

    /// Plans this frame: `draws` as posed, `shadow_visible` what culling kept for the map,
    /// `view_proj` the map's projection, `palette` the joint palette, `morph_weights` the
    /// morph weights, `targets` the identity of the cache's images.
    pub fn update(
        &mut self,
        draws: &[GpuDraw],
        shadow_visible: &[bool],
        view_proj: Mat4,
        palette: &[Mat4],
        morph_weights: &[f32],
        targets: u64,
    ) -> &ShadowFrame {
        let f = self.frame;
        self.frame += 1;
        let n = draws.len();
        self.models.resize(n, [0; 16]);
        self.moved_at.resize(n, None);
        let mut static_draws = vec![false; n];
        let mut dynamic_draws = vec![false; n];
        for (i, d) in draws.iter().enumerate() {
            let m = bits(&d.push.model);
            if self.models[i] != m {
                self.models[i] = m;
                self.moved_at[i] = Some(f);
            }
            let moving = self.always_moving.get(i).copied().unwrap_or(true)
                || self.moved_at[i].is_some_and(|at| f - at < MOVING_FRAMES);
            let shown = shadow_visible.get(i).copied().unwrap_or(true);
            static_draws[i] = shown && !moving;
            dynamic_draws[i] = shown && moving;
        }
        let key = bits(&view_proj.to_cols_array());
        let reason = if self.key.is_none() {
            Some("first")
        } else if self.invalid || targets != self.targets {
            Some("targets")
        } else if self.key != Some(key) {
            Some("fit")
        } else if self.cached != static_draws {
            Some("casters")
        } else {
            None
        };
        let redraw = reason.is_some();
        if redraw {
            self.key = Some(key);
            self.cached.clone_from(&static_draws);
            self.targets = targets;
            self.invalid = false;
        }
        let size = self.size;
        let mut dirty: Option<TexelRect> = None;
        for (i, d) in draws.iter().enumerate() {
            if !dynamic_draws[i] {
                continue;
            }
            let r = match self.world_bounds(i, d, palette, morph_weights) {
                Some((lo, hi)) => project(view_proj, lo, hi, size),
                None => Some(TexelRect::full(size)),
            };
            if let Some(r) = r {
                dirty = Some(dirty.map_or(r, |d| d.union(r)));
            }
        }
        let full = TexelRect::full(size);
        let restore = if redraw { Some(full) } else { self.drawn };
        self.drawn = dirty;
        let (mut blur_h, mut blur_v, mut restore_blurred) = (None, None, None);
        if let Some(r) = self.blur_radius {
            // The blurred moments differ from the blurred cache only within the radius of a
            // changed texel (and a texel to spare); the vertical pass reads the horizontal
            // one's result as far again.
            blur_v = dirty.map(|d| d.dilate(r + 1, r + 1, size));
            blur_h = blur_v.map(|v| v.dilate(0, r + 1, size));
            restore_blurred = if redraw { Some(full) } else { self.blurred };
            self.blurred = blur_v;
        }
        let area = |r: Option<TexelRect>| r.map_or(0, |r| r.area());
        let count = |v: &[bool]| v.iter().filter(|x| **x).count() as u64;
        self.stats.frames += 1;
        self.stats.redraws += u64::from(redraw);
        self.stats.last_redraw_reason = reason;
        self.stats.static_casters = count(&static_draws);
        self.stats.dynamic_casters = count(&dynamic_draws);
        self.stats.dirty_texels = area(dirty);
        self.stats.restored_texels = area(restore) + area(restore_blurred);
        self.stats.blurred_texels = area(blur_h) + area(blur_v);
        self.plan = ShadowFrame {
            redraw,
            static_draws,
            dynamic_draws,
            restore,
            restore_blurred,
            scissor: dirty,
            blur_h,
            blur_v,
        };
        &self.plan
    }

    /// A moving draw's world-space bounds this frame, None when unknown (unbounded).
    fn world_bounds(&self, i: usize, d: &GpuDraw, palette: &[Mat4], weights: &[f32]) -> Option<(Vec3, Vec3)> {
        // Morph targets displace vertices before the transform: grow the bind-space boxes.
        let targets = (d.push.skin[3] & 0xff) as usize;
        let first = (d.push.skin[3] >> 8) as usize;
        let mut grow = Vec3::ZERO;
        for (k, e) in self.morph_extent.get(i)?.iter().enumerate().take(targets) {
            let w = weights.get(first + k).copied().unwrap_or(0.0);
            if !w.is_finite() {
                return None;
            }
            grow += *e * w.abs();
        }
        if d.skinned.is_some() {
            let boxes = self.skin_boxes.get(i)?.as_ref()?;
            let base = d.push.skin[0] as usize;
            let mut acc: Option<(Vec3, Vec3)> = None;
            for (j, lo, hi) in boxes {
                let m = *palette.get(base + *j as usize)?;
                let (wlo, whi) = super::culling::world_bounds(m, (*lo - grow, *hi + grow));
                acc = Some(acc.map_or((wlo, whi), |(a, b)| (a.min(wlo), b.max(whi))));
            }
            return acc;
        }
        let (lo, hi) = (*self.mesh_bounds.get(i)?)?;
        Some(super::culling::world_bounds(Mat4::from_cols_array(&d.push.model), (lo - grow, hi + grow)))
    }
}

/// The boxes of a skinned mesh's vertices per joint; None if a weight is negative or not
/// finite (the vertex is then no convex combination).
fn skin_boxes_of(m: &crate::scene::Mesh) -> Option<SkinBoxes> {
    let mut boxes: Vec<Option<(Vec3, Vec3)>> = Vec::new();
    for (v, s) in m.vertices.iter().zip(&m.skin) {
        let p = Vec3::from_array(v.position);
        for (j, w) in s.joints.iter().zip(s.weights) {
            if !(w >= 0.0 && w.is_finite()) {
                return None;
            }
            if w == 0.0 {
                continue;
            }
            let j = *j as usize;
            if boxes.len() <= j {
                boxes.resize(j + 1, None);
            }
            boxes[j] = Some(boxes[j].map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        }
    }
    Some(boxes.into_iter().enumerate().filter_map(|(j, b)| b.map(|(lo, hi)| (j as u32, lo, hi))).collect())
}

/// The texels a world box covers in the map (`view_proj`, `size` texels).
fn project(view_proj: Mat4, lo: Vec3, hi: Vec3, size: u32) -> Option<TexelRect> {
    let (mut a, mut b) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for i in 0..8 {
        let p = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let c = view_proj * p.extend(1.0);
        let t = [(c.x / c.w * 0.5 + 0.5) * size as f32, (c.y / c.w * 0.5 + 0.5) * size as f32];
        for k in 0..2 {
            a[k] = a[k].min(t[k]);
            b[k] = b[k].max(t[k]);
        }
    }
    TexelRect::covering(a, b, size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rects_cover_their_box_with_a_margin_and_stay_in_the_map() {
        let r = TexelRect::covering([10.2, 20.7], [30.1, 21.0], 64).unwrap();
        assert_eq!(r, TexelRect { x0: 8, y0: 18, x1: 33, y1: 23 });
        assert_eq!(TexelRect::covering([-5.0, -5.0], [1.0, 1.0], 64).unwrap().x0, 0);
        assert_eq!(TexelRect::covering([60.0, 60.0], [90.0, 90.0], 64).unwrap().x1, 64);
        assert!(TexelRect::covering([70.0, 0.0], [90.0, 5.0], 64).is_none(), "off the map");
        assert_eq!(TexelRect::covering([f32::NAN, 0.0], [1.0, 1.0], 64), Some(TexelRect::full(64)));
        let d = r.dilate(5, 30, 64);
        assert_eq!(d, TexelRect { x0: 3, y0: 0, x1: 38, y1: 53 });
    }
}
