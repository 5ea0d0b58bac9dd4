//! KHR_texture_transform and EXT_texture_webp through the loader and the real pipeline. The
//! files are made here: four unit quads that fill a square view, each with its own material,
//! and 4x4 textures sampled NEAREST, so that every pixel's colour is the texel the transform
//! says (computed here in f64 from the extension's definition, not from the loader's code).

mod common;

use common::TempDir;

use std::path::Path;

use serde_json::{json, Value};
use yamidama::app::headless::render_scene;
use yamidama::assets::gltf_scene;
use yamidama::render::frame_data::View;

/// Render size (square, so that the view shows exactly the 2x2 m the quads cover).
const SIZE: u32 = 64;

/// The colour texture: texel (i, j) (column, row from the top) is (40 + 60 i, 40 + 60 j, 128).
fn colour_texel(i: usize, j: usize) -> [u8; 4] {
    [40 + 60 * i as u8, 40 + 60 * j as u8, 128, 255]
}

/// The data texture: texel k = 4 j + i holds R rising and G falling with k (occlusion in R,
/// roughness in G, a tangent-space normal leaning from -x to +x), B 255.
fn data_texel(i: usize, j: usize) -> [u8; 4] {
    let k = (4 * j + i) as u8;
    [30 + 13 * k, 225 - 13 * k, 255, 255]
}

fn pixels(texel: fn(usize, usize) -> [u8; 4]) -> Vec<u8> {
    (0..16).flat_map(|k| texel(k % 4, k / 4)).collect()
}

fn png(texel: fn(usize, usize) -> [u8; 4]) -> Vec<u8> {
    let img = image::RgbaImage::from_raw(4, 4, pixels(texel)).unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn webp(texel: fn(usize, usize) -> [u8; 4]) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut out)
        .encode(&pixels(texel), 4, 4, image::ExtendedColorType::Rgba8)
        .unwrap();
    out
}

/// Quad q's top-left corner in the XY plane: q = 0 top-left, 1 top-right, 2 bottom-left,
/// 3 bottom-right, each 1 m square, together covering [-1, 1]^2.
fn quad_corner(q: usize) -> (f64, f64) {
    (if q.is_multiple_of(2) { -1.0 } else { 0.0 }, if q < 2 { 1.0 } else { 0.0 })
}

/// Writes the four quads' geometry (positions, normals, TEXCOORD_0 with (0, 0) at each quad's
/// top-left corner, TEXCOORD_1 = TEXCOORD_0 with u and v swapped) and returns the glTF with
/// `materials`, `textures` and `images` filled in, a camera 2 m in front whose view is the
/// 2x2 m the quads cover, and a NEAREST, REPEAT sampler 0.
fn quads_gltf(dir: &TempDir, materials: Vec<Value>, textures: Value, images: Value, extensions: &[&str]) -> Value {
    let mut bin: Vec<u8> = Vec::new();
    let mut accessors = Vec::new();
    let mut primitives = Vec::new();
    let mut views = Vec::new();
    for q in 0..4 {
        let (x0, y0) = quad_corner(q);
        let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
        let mut attribute = |values: Vec<f32>, components: usize, kind: &str| {
            let (min, max): (Vec<f32>, Vec<f32>) = (0..components)
                .map(|c| {
                    let col = values.iter().skip(c).step_by(components);
                    (col.clone().copied().fold(f32::MAX, f32::min), col.copied().fold(f32::MIN, f32::max))
                })
                .unzip();
            views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": values.len() * 4}));
            bin.extend(values.iter().flat_map(|v| v.to_le_bytes()));
            accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": 4, "type": kind, "min": min, "max": max}));
            accessors.len() - 1
        };
        let position =
            attribute(corners.iter().flat_map(|(u, v)| [(x0 + u) as f32, (y0 - v) as f32, 0.0]).collect(), 3, "VEC3");
        let normal = attribute(corners.iter().flat_map(|_| [0.0, 0.0, 1.0]).collect(), 3, "VEC3");
        let uv0 = attribute(corners.iter().flat_map(|(u, v)| [*u as f32, *v as f32]).collect(), 2, "VEC2");
        let uv1 = attribute(corners.iter().flat_map(|(u, v)| [*v as f32, *u as f32]).collect(), 2, "VEC2");
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": 12}));
        // Counter-clockwise seen from +Z: top-left, bottom-left, top-right; top-right, bottom-left, bottom-right.
        bin.extend([0u16, 2, 1, 1, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5123, "count": 6, "type": "SCALAR"}));
        primitives.push(json!({
            "attributes": {"POSITION": position, "NORMAL": normal, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1},
            "indices": accessors.len() - 1,
            "material": q
        }));
    }
    dir.write("quads.bin", &bin);
    let mut gltf = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "quads.bin", "byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": primitives}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 2.0 * 0.5f64.atan(), "aspectRatio": 1.0, "znear": 0.1, "zfar": 10.0}}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0.0, 0.0, 2.0]}],
        "scenes": [{"nodes": [0, 1]}],
        "scene": 0,
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "materials": materials,
        "textures": textures,
        "images": images,
    });
    if !extensions.is_empty() {
        gltf["extensionsUsed"] = json!(extensions);
    }
    gltf
}

/// One KHR_texture_transform: (offset, rotation, scale, texCoord).
type Transform = Option<([f64; 2], f64, [f64; 2], Option<u64>)>;

/// The textureInfo `{"index": texture}` with the transform, if any.
fn texture_info(texture: usize, t: Transform) -> Value {
    let mut info = json!({"index": texture});
    if let Some((offset, rotation, scale, tex_coord)) = t {
        let mut ext = json!({"offset": offset, "rotation": rotation, "scale": scale});
        if let Some(set) = tex_coord {
            ext["texCoord"] = json!(set);
        }
        info["extensions"] = json!({"KHR_texture_transform": ext});
    }
    info
}

/// The texel (column, row) a pixel of quad `q` shows through transform `t`, by the
/// extension's definition: uv' = T(offset) R(rotation) S(scale) uv, R = [[cos, sin], [-sin,
/// cos]] (counter-clockwise in UV space, whose v points down), REPEAT wrapping. None for
/// pixels within a hair of a texel or quad edge (where rounding may pick either side).
fn expected_texel(px: u32, py: u32, t: Transform) -> Option<(usize, usize, usize)> {
    // The camera sees [-1, 1]^2 at the quads' plane; pixel centres map to it linearly.
    let x = 2.0 * (px as f64 + 0.5) / SIZE as f64 - 1.0;
    let y = 1.0 - 2.0 * (py as f64 + 0.5) / SIZE as f64;
    let q = usize::from(x > 0.0) + 2 * usize::from(y < 0.0);
    let (x0, y0) = quad_corner(q);
    let (u0, v0) = (x - x0, y0 - y);
    let margin = 1.5 / SIZE as f64;
    if u0.min(v0) < margin || u0.max(v0) > 1.0 - margin {
        return None;
    }
    let (offset, rotation, scale, tex_coord) = t.unwrap_or(([0.0; 2], 0.0, [1.0; 2], None));
    let (u, v) = if tex_coord == Some(1) { (v0, u0) } else { (u0, v0) };
    let (s, c) = rotation.sin_cos();
    let (su, sv) = (u * scale[0], v * scale[1]);
    let (tu, tv) = (c * su + s * sv + offset[0], -s * su + c * sv + offset[1]);
    let (fu, fv) = ((tu * 4.0).rem_euclid(4.0), (tv * 4.0).rem_euclid(4.0));
    // A pixel is 8 |scale| / SIZE texels wide (a quad is SIZE / 2 pixels and 4 |scale|
    // texels); keep a quarter of a pixel from texel edges.
    let edge = 0.25 * 8.0 * scale[0].abs().max(scale[1].abs()) / SIZE as f64;
    let near_edge = |f: f64| (f - f.round()).abs() < edge;
    if near_edge(fu) || near_edge(fv) {
        return None;
    }
    Some((q, fu as usize, fv as usize))
}

fn render(
    path: &Path,
    view: View,
    configure: impl FnOnce(&mut yamidama::app::headless::RenderArgs),
) -> image::RgbaImage {
    let scene = gltf_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut args = common::small_render(SIZE, SIZE);
    args.frames = 1;
    args.view = view;
    configure(&mut args);
    let out = render_scene(&scene, &args, &[]).expect("render");
    common::assert_no_validation_messages(&out.stats, &out.validation_messages);
    out.image
}

/// Every checkable pixel shows its expected texel's colour (within rounding); each quad has
/// enough checkable pixels to mean something.
fn assert_texels(img: &image::RgbaImage, what: &str, transforms: &[Transform; 4], texel: fn(usize, usize) -> [u8; 4]) {
    let mut checked = [0; 4];
    for py in 0..SIZE {
        for px in 0..SIZE {
            let q = usize::from(px >= SIZE / 2) + 2 * usize::from(py >= SIZE / 2);
            let Some((q2, i, j)) = expected_texel(px, py, transforms[q]) else { continue };
            assert_eq!(q, q2);
            let (want, got) = (texel(i, j), img.get_pixel(px, py).0);
            let close = (0..3).all(|c| (want[c] as i32 - got[c] as i32).abs() <= 12);
            assert!(close, "{what}: pixel ({px}, {py}) of quad {q} shows {got:?}, texel ({i}, {j}) is {want:?}");
            checked[q] += 1;
        }
    }
    assert!(checked.iter().all(|n| *n > 200), "{what}: too few pixels checked per quad: {checked:?}");
}

/// Views whose colour is a monotonic function of a texel value (roughness, a normal's x,
/// occlusion under ambient light): the pixels of each expected texel must lie strictly
/// between those of the texels below and above it in `key`, so the picture is the transform's.
fn assert_ordered(
    img: &image::RgbaImage,
    what: &str,
    transforms: &[Transform; 4],
    key: impl Fn(usize, usize) -> i32,
    observe: impl Fn([u8; 4]) -> i32,
) {
    // Per quad, per texel k: the (min, max) observation.
    let mut seen = [[None::<(i32, i32)>; 16]; 4];
    for py in 0..SIZE {
        for px in 0..SIZE {
            let q = usize::from(px >= SIZE / 2) + 2 * usize::from(py >= SIZE / 2);
            let Some((_, i, j)) = expected_texel(px, py, transforms[q]) else { continue };
            let o = observe(img.get_pixel(px, py).0);
            let e = &mut seen[q][4 * j + i];
            *e = Some(e.map_or((o, o), |(lo, hi)| (lo.min(o), hi.max(o))));
        }
    }
    for (q, texels) in seen.iter().enumerate() {
        let mut present: Vec<(i32, (i32, i32))> =
            texels.iter().enumerate().filter_map(|(k, s)| s.map(|s| (key(k % 4, k / 4), s))).collect();
        assert!(present.len() >= 4, "{what}: quad {q} shows only {} texels", present.len());
        present.sort();
        for w in present.windows(2) {
            assert!(w[0].1 .1 < w[1].1 .0, "{what}: quad {q}: texels in key order overlap: {present:?}");
        }
    }
}

/// Transforms per slot and quad (quad 0 of the base colour has none: the identity path).
const BASE: [Transform; 4] = [
    None,
    Some(([0.25, -0.5], 0.0, [1.0, 1.0], None)),
    Some(([0.0, 0.0], 0.4, [1.0, 1.0], None)),
    // The texCoord override: the textureInfo says TEXCOORD_0, the extension TEXCOORD_1.
    Some(([0.1, 0.3], -1.1, [1.5, -0.75], Some(1))),
];
const EMISSIVE: [Transform; 4] = [
    Some(([0.0, 0.0], 0.0, [2.0, 3.0], None)),
    Some(([0.0, 0.0], 2.5, [1.0, 1.0], None)),
    None,
    Some(([0.6, 0.1], 0.7, [-1.25, 1.0], Some(0))),
];
const ROUGHNESS: [Transform; 4] = [
    Some(([0.0, 0.0], -0.6, [1.5, 1.5], None)),
    None,
    Some(([0.3, 0.7], 0.0, [1.0, -1.0], None)),
    Some(([0.0, 0.0], 1.0, [0.8, 1.2], Some(1))),
];
const NORMAL: [Transform; 4] = [
    Some(([0.5, 0.0], 0.0, [1.0, 1.0], None)),
    Some(([0.0, 0.2], -0.3, [1.2, 1.2], None)),
    Some(([0.0, 0.0], 3.0, [1.0, 1.0], None)),
    None,
];
const OCCLUSION: [Transform; 4] = [
    Some(([0.0, 0.0], 0.9, [1.0, 1.0], None)),
    Some(([0.1, 0.1], 0.0, [2.0, 2.0], None)),
    None,
    Some(([0.0, 0.5], -0.5, [1.0, 1.5], Some(1))),
];

/// Every slot the G-buffer samples applies its own transform (offset, rotation, scale and the
/// texCoord override, together and alone): base colour and emission show their texels'
/// colours; roughness, the normal map and occlusion their texels' order. Textures: 0 colour
/// (PNG), 1 data (PNG).
#[test]
fn texture_transforms_move_every_slot_as_the_extension_says() {
    let dir = TempDir::new("textures-transform");
    dir.write("colour.png", &png(colour_texel));
    dir.write("data.png", &png(data_texel));
    let textures = json!([{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}]);
    let images = json!([{"uri": "colour.png"}, {"uri": "data.png"}]);
    let ext = ["KHR_texture_transform"];
    let materials = (0..4)
        .map(|q| {
            json!({
                "pbrMetallicRoughness": {
                    "baseColorTexture": texture_info(0, BASE[q]),
                    "metallicRoughnessTexture": texture_info(1, ROUGHNESS[q]),
                    "metallicFactor": 0.0
                },
                "emissiveTexture": texture_info(0, EMISSIVE[q]),
                "emissiveFactor": [1.0, 1.0, 1.0],
                "normalTexture": texture_info(1, NORMAL[q]),
            })
        })
        .collect();
    let path = dir.write(
        "transforms.gltf",
        &serde_json::to_vec(&quads_gltf(&dir, materials, textures.clone(), images.clone(), &ext)).unwrap(),
    );
    assert_texels(&render(&path, View::Albedo, |_| ()), "base colour", &BASE, colour_texel);
    assert_texels(&render(&path, View::Emission, |_| ()), "emission", &EMISSIVE, colour_texel);
    // Roughness is the texel's G, shown as grey.
    let g = |i, j| data_texel(i, j)[1] as i32;
    assert_ordered(&render(&path, View::Roughness, |_| ()), "roughness", &ROUGHNESS, g, |p| p[0] as i32);
    // The tangent frame is the quad's (+X, +Y): the normal's x rises with the texel's R.
    let r = |i, j| data_texel(i, j)[0] as i32;
    assert_ordered(&render(&path, View::Normal, |_| ()), "normal map", &NORMAL, r, |p| p[0] as i32);

    // Occlusion alone, seen in the ambient light (no sun): brighter where the texel's R is.
    let materials = (0..4)
        .map(|q| json!({"pbrMetallicRoughness": {"metallicFactor": 0.0}, "occlusionTexture": texture_info(1, OCCLUSION[q])}))
        .collect();
    // KHR_texture_transform marked required this time: the loader reads it, so accepts it.
    let mut gltf = quads_gltf(&dir, materials, textures, images, &ext);
    gltf["extensionsRequired"] = json!(ext);
    let path = dir.write("occlusion.gltf", &serde_json::to_vec(&gltf).unwrap());
    let lit = render(&path, View::LitNoPost, |a| a.settings.sun_intensity = 0.0);
    assert_ordered(&lit, "occlusion", &OCCLUSION, r, |p| p[0] as i32 + p[1] as i32 + p[2] as i32);
}

/// EXT_texture_webp: the extension's WebP image is used when it decodes, whether the
/// extension is required (no core `source`) or not (a PNG fallback in `source`); when it does
/// not (a format we do not read, or a truncated WebP, which the validator does not look into,
/// so the file is still valid) the fallback is used, or with none the texture is left out.
#[test]
fn webp_textures_are_used_with_and_without_a_fallback() {
    let dir = TempDir::new("textures-webp");
    let colour = webp(colour_texel);
    dir.write("colour.webp", &colour);
    dir.write("broken.webp", &colour[..colour.len() / 2]);
    dir.write("magenta.png", &png(|_, _| [255, 0, 255, 255]));
    // KTX2's identifier, then nothing: a format this program does not read.
    dir.write("texture.ktx2", b"\xabKTX 20\xbb\r\n\x1a\n");
    let file = |name: &str, texture: Value, images: Value, required: bool| {
        let materials = (0..4).map(|_| json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})).collect();
        let mut gltf = quads_gltf(&dir, materials, json!([texture]), images, &["EXT_texture_webp"]);
        if required {
            gltf["extensionsRequired"] = json!(["EXT_texture_webp"]);
        }
        dir.write(name, &serde_json::to_vec(&gltf).unwrap())
    };
    let webp_of = |image: usize| json!({"EXT_texture_webp": {"source": image}});
    let base_pixels = |path: &Path| {
        let scene = gltf_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.images.len(), 1, "{}", path.display());
        scene.images[0].rgba8.clone()
    };
    let images = json!([{"uri": "magenta.png"}, {"uri": "colour.webp"}]);
    let with_fallback =
        file("fallback.gltf", json!({"source": 0, "sampler": 0, "extensions": webp_of(1)}), images, false);
    assert_eq!(base_pixels(&with_fallback), pixels(colour_texel), "the WebP image, not the PNG fallback");

    let images = json!([{"uri": "colour.webp"}]);
    let required = file("required.gltf", json!({"sampler": 0, "extensions": webp_of(0)}), images, true);
    assert_eq!(base_pixels(&required), pixels(colour_texel));
    assert_texels(&render(&required, View::Albedo, |_| ()), "WebP base colour", &[None; 4], colour_texel);

    let images = json!([{"uri": "magenta.png"}, {"uri": "texture.ktx2"}]);
    let unknown = file("unknown.gltf", json!({"source": 0, "sampler": 0, "extensions": webp_of(1)}), images, false);
    assert_eq!(
        base_pixels(&unknown),
        pixels(|_, _| [255, 0, 255, 255]),
        "the fallback, when the extension's image is not read"
    );

    let images = json!([{"uri": "magenta.png"}, {"uri": "broken.webp"}]);
    let broken = file("broken.gltf", json!({"source": 0, "sampler": 0, "extensions": webp_of(1)}), images, false);
    assert_eq!(base_pixels(&broken), pixels(|_, _| [255, 0, 255, 255]), "the fallback, when the WebP is broken");
    let images = json!([{"uri": "broken.webp"}]);
    let alone = file("broken-alone.gltf", json!({"sampler": 0, "extensions": webp_of(0)}), images, true);
    let scene = gltf_scene::load(&alone).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.images.is_empty() && scene.draws.iter().all(|d| d.material.base_color_texture.is_none()));
}
