//! Procedural material textures: stone walls, flagstone floors, wood, metal and cloth, each as
//! an albedo map (sRGB), a tangent-space normal map and an occlusion-roughness-metallic map
//! (glTF's packing: R occlusion, G roughness, B metallic), all tiling seamlessly.
//!
//! Everything comes from a hashed value noise with integer lattice periods, so the images are
//! the same on every run and tile at their edges. Roughness stays high on stone (0.6 to 0.95)
//! so torch-lit floors read as stone rather than mirrors; metal is rough enough (0.3 to 0.55)
//! to keep highlights broad.

use glam::{Vec2, Vec3};
use image::RgbaImage;

/// One material's three maps.
pub struct TextureSet {
    pub name: &'static str,
    pub albedo: RgbaImage,
    pub normal: RgbaImage,
    pub orm: RgbaImage,
}

/// What a generator says about one texel.
struct Texel {
    /// Linear albedo.
    albedo: Vec3,
    /// Relative height in texels' worth of units (its slope makes the normal map).
    height: f32,
    occlusion: f32,
    roughness: f32,
    metallic: f32,
}

fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h =
        (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_216.0
}

/// Smooth value noise in [0, 1] with period `period` lattice cells in both directions.
fn value_noise(p: Vec2, period: i32, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let u = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let (x, y) = (i.x as i32, i.y as i32);
    let h = |dx: i32, dy: i32| hash((x + dx).rem_euclid(period), (y + dy).rem_euclid(period), seed);
    let a = h(0, 0) + (h(1, 0) - h(0, 0)) * u.x;
    let b = h(0, 1) + (h(1, 1) - h(0, 1)) * u.x;
    a + (b - a) * u.y
}

/// Fractal noise in [0, 1] over `uv` in [0, 1): `base` cells at the first octave, tiling.
fn fbm(uv: Vec2, base: i32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut period) = (0.0, 0.5, 0.0, base);
    for o in 0..octaves {
        sum += amp * value_noise(uv * period as f32, period, seed.wrapping_add(o * 101));
        norm += amp;
        amp *= 0.5;
        period *= 2;
    }
    sum / norm
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

fn unorm(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Runs a generator over every texel and derives the normal map from the height field
/// (central differences, wrapping, so the normal map tiles too).
fn build(name: &'static str, size: u32, bump: f32, f: impl Fn(Vec2) -> Texel) -> TextureSet {
    let n = size as usize;
    let texels: Vec<Texel> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            f(Vec2::new((x as f32 + 0.5) / size as f32, (y as f32 + 0.5) / size as f32))
        })
        .collect();
    let mut albedo = RgbaImage::new(size, size);
    let mut normal = RgbaImage::new(size, size);
    let mut orm = RgbaImage::new(size, size);
    let h = |x: usize, y: usize| texels[(y % n) * n + (x % n)].height;
    for y in 0..n {
        for x in 0..n {
            let t = &texels[y * n + x];
            albedo.put_pixel(
                x as u32,
                y as u32,
                image::Rgba([linear_to_srgb(t.albedo.x), linear_to_srgb(t.albedo.y), linear_to_srgb(t.albedo.z), 255]),
            );
            // glTF's convention: +X right, +Y up in the image (towards row 0), +Z out.
            let dx = (h(x + 1, y) - h(x + n - 1, y)) * 0.5;
            let drow = (h(x, y + 1) - h(x, y + n - 1)) * 0.5;
            let nv = Vec3::new(-dx * bump, drow * bump, 1.0).normalize();
            normal.put_pixel(
                x as u32,
                y as u32,
                image::Rgba([unorm(nv.x * 0.5 + 0.5), unorm(nv.y * 0.5 + 0.5), unorm(nv.z * 0.5 + 0.5), 255]),
            );
            orm.put_pixel(
                x as u32,
                y as u32,
                image::Rgba([unorm(t.occlusion), unorm(t.roughness), unorm(t.metallic), 255]),
            );
        }
    }
    TextureSet { name, albedo, normal, orm }
}

/// Distance to the nearest brick edge (in uv units) and the brick's id, for `rows` courses of
/// `cols` bricks with every other course shifted by half a brick.
fn bricks(uv: Vec2, cols: i32, rows: i32) -> (f32, i32, i32) {
    let row = (uv.y * rows as f32).floor();
    let shift = if (row as i32) % 2 == 1 { 0.5 } else { 0.0 };
    let u = uv.x * cols as f32 + shift;
    let col = u.floor();
    let fu = u - col;
    let fv = uv.y * rows as f32 - row;
    let d = (fu.min(1.0 - fu) / cols as f32).min(fv.min(1.0 - fv) / rows as f32);
    (d, (col as i32).rem_euclid(cols), row as i32)
}

/// Dressed stone blocks in mortar: four courses of three blocks per tile.
pub fn stone_wall(size: u32) -> TextureSet {
    build("stone_wall", size, 6.0, |uv| {
        let (d, c, r) = bricks(uv, 3, 4);
        let mortar = 0.012;
        let edge = smoothstep(0.0, mortar, d);
        let block_tint = hash(c, r, 7);
        let grain = fbm(uv, 8, 5, 11);
        let pits = fbm(uv, 32, 2, 13);
        let base = Vec3::new(0.20, 0.185, 0.17) * (0.75 + 0.5 * block_tint) * (0.8 + 0.4 * grain);
        let mortar_col = Vec3::new(0.12, 0.11, 0.10) * (0.8 + 0.3 * pits);
        let height = edge * (0.7 + 0.3 * smoothstep(0.0, 0.05, d)) + 0.25 * grain + 0.08 * pits;
        Texel {
            albedo: mortar_col.lerp(base, edge),
            height: height * 0.05 * size as f32 / 64.0,
            occlusion: 0.55 + 0.45 * edge,
            roughness: 0.95 - 0.15 * edge * grain,
            metallic: 0.0,
        }
    })
}

/// Large worn flagstones: two by two per tile, with smoother worn centres.
pub fn stone_floor(size: u32) -> TextureSet {
    build("stone_floor", size, 5.0, |uv| {
        let (d, c, r) = bricks(uv, 2, 2);
        let edge = smoothstep(0.0, 0.015, d);
        let tint = hash(c, r, 21);
        let grain = fbm(uv, 6, 5, 23);
        let wear = smoothstep(0.02, 0.2, d);
        let crack_field = fbm(uv, 4, 4, 29);
        let cracks = 0.6 * smoothstep(0.485, 0.5, crack_field) * (1.0 - smoothstep(0.5, 0.515, crack_field));
        let base = Vec3::new(0.17, 0.16, 0.15) * (0.8 + 0.4 * tint) * (0.85 + 0.3 * grain);
        Texel {
            albedo: Vec3::new(0.08, 0.075, 0.07).lerp(base, edge) * (1.0 - 0.4 * cracks),
            height: (edge * 0.8 + 0.2 * grain - 0.3 * cracks) * 0.05 * size as f32 / 64.0,
            occlusion: 0.6 + 0.4 * edge,
            // Worn centres are smoother, but never mirror-like.
            roughness: 0.88 - 0.22 * wear * grain,
            metallic: 0.0,
        }
    })
}

/// Planks with grain along U.
pub fn wood(size: u32) -> TextureSet {
    build("wood", size, 3.0, |uv| {
        let planks = 4;
        let p = uv.y * planks as f32;
        let plank = p.floor() as i32;
        let fv = p - p.floor();
        let gap = smoothstep(0.0, 0.04, fv.min(1.0 - fv));
        let warp = fbm(Vec2::new(uv.x, uv.y), 4, 3, 31 + plank as u32);
        let rings = ((uv.y * 40.0 + warp * 6.0 + hash(plank, 0, 37) * 10.0) * std::f32::consts::TAU).sin() * 0.5 + 0.5;
        let fibre = fbm(Vec2::new(uv.x * 1.0, uv.y * 1.0), 16, 3, 41);
        let base = Vec3::new(0.30, 0.17, 0.08)
            * (0.7 + 0.3 * rings)
            * (0.85 + 0.3 * fibre)
            * (0.85 + 0.3 * hash(plank, 1, 43));
        Texel {
            albedo: base * (0.3 + 0.7 * gap),
            height: (gap * 0.6 + 0.15 * rings + 0.1 * fibre) * 0.04 * size as f32 / 64.0,
            occlusion: 0.5 + 0.5 * gap,
            roughness: 0.62 + 0.2 * fibre,
            metallic: 0.0,
        }
    })
}

/// Dark forged iron with scratches and patches of rust (rust is rough and not metallic);
/// `rust` from 0 (almost none) to 1 (the fortress's old fittings).
pub fn metal(size: u32, rust: f32) -> TextureSet {
    build("metal", size, 2.0, move |uv| {
        let brushed = fbm(Vec2::new(uv.x, uv.y * 0.125), 64, 2, 51);
        let rust = smoothstep(0.7 - 0.15 * rust, 0.75 - 0.05 * rust, fbm(uv, 4, 5, 53));
        let dents = fbm(uv, 8, 3, 57);
        let iron = Vec3::new(0.42, 0.42, 0.44) * (0.85 + 0.3 * brushed);
        let rusty = Vec3::new(0.28, 0.12, 0.05) * (0.8 + 0.4 * dents);
        Texel {
            albedo: iron.lerp(rusty, rust),
            height: (0.3 * dents + 0.2 * rust + 0.05 * brushed) * 0.04 * size as f32 / 64.0,
            occlusion: 1.0 - 0.2 * rust,
            roughness: (0.32 + 0.2 * brushed).max(rust * 0.9),
            metallic: 1.0 - rust,
        }
    })
}

/// Overlapping scales (the boss's hide): rows of rounded bumps, darker in the gaps.
pub fn scales(size: u32, tint: Vec3) -> TextureSet {
    build("scales", size, 5.0, move |uv| {
        let (d, c, r) = bricks(uv, 8, 16);
        let bump = smoothstep(0.0, 0.03, d);
        let sheen = fbm(uv, 8, 3, 71);
        let cell = hash(c, r, 73);
        Texel {
            albedo: tint * (0.6 + 0.4 * bump) * (0.8 + 0.4 * cell) * (0.85 + 0.3 * sheen),
            height: bump * 0.05 * size as f32 / 64.0,
            occlusion: 0.5 + 0.5 * bump,
            roughness: 0.55 + 0.3 * (1.0 - bump) + 0.1 * sheen,
            metallic: 0.0,
        }
    })
}

/// Woven cloth in a given linear tint.
pub fn cloth(name: &'static str, size: u32, tint: Vec3) -> TextureSet {
    build(name, size, 2.5, move |uv| {
        let threads = 48.0;
        let wx = (uv.x * threads * std::f32::consts::TAU).sin();
        let wy = (uv.y * threads * std::f32::consts::TAU).sin();
        let over = if ((uv.x * threads).floor() as i32 + (uv.y * threads).floor() as i32) % 2 == 0 { wx } else { wy };
        let dirt = fbm(uv, 4, 4, 61);
        Texel {
            albedo: tint * (0.8 + 0.15 * over) * (0.7 + 0.5 * dirt),
            height: (over * 0.5 + 0.5) * 0.02 * size as f32 / 64.0,
            occlusion: 0.8 + 0.2 * (over * 0.5 + 0.5),
            roughness: 0.92,
            metallic: 0.0,
        }
    })
}

/// PNG bytes of an image, the same bytes for the same pixels on every run.
pub fn png_bytes(img: &RgbaImage) -> Vec<u8> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgba8)
    .expect("encoding PNG into memory cannot fail");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_tiles_and_stays_in_range() {
        for i in 0..64 {
            let v = i as f32 / 64.0;
            let a = fbm(Vec2::new(0.0, v), 4, 4, 3);
            let b = fbm(Vec2::new(1.0, v), 4, 4, 3);
            assert!((a - b).abs() < 1e-5, "fbm must wrap at u = 1");
            assert!((0.0..=1.0).contains(&a));
        }
    }

    #[test]
    fn maps_are_plausible_pbr() {
        for set in [
            stone_wall(32),
            stone_floor(32),
            wood(32),
            metal(32, 1.0),
            scales(32, Vec3::splat(0.3)),
            cloth("cloth", 32, Vec3::splat(0.3)),
        ] {
            let rough: Vec<f32> = set.orm.pixels().map(|p| p[1] as f32 / 255.0).collect();
            let min = rough.iter().cloned().fold(1.0, f32::min);
            assert!(min > 0.25, "{}: roughness {min} would be mirror-like", set.name);
            // Normal maps face out of the surface.
            assert!(set.normal.pixels().all(|p| p[2] > 128), "{}", set.name);
            // Albedo stays within physically plausible bounds (no pure black or white).
            let max = set.albedo.pixels().map(|p| p[0].max(p[1]).max(p[2])).max().unwrap();
            assert!(max < 240, "{}: albedo {max}", set.name);
        }
    }
}
