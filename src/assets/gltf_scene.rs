//! glTF 2.0 files (`.gltf`, `.glb`) as scenes: meshes (with vertex colours), metallic-roughness
//! materials (factors, base-colour, metallic-roughness and emissive textures with their
//! samplers, KHR_materials_emissive_strength, KHR_materials_unlit, double-sided), the node
//! hierarchy, KHR_lights_punctual lights (the first directional one becomes the sun) and the
//! first perspective camera; without a camera, one frames the bounds, with default sky.
//!
//! Normal and occlusion maps are read (normal maps with supplied tangents or MikkTSpace ones),
//! and skins (joints, weights, inverse bind matrices) with the node hierarchy and clips become
//! a `Rig` for GPU skinning and node animation; morph targets (positions and normals) blend
//! on the GPU; attributes may use any component type (KHR_mesh_quantization, sparse
//! accessors: `accessor.rs`); textures sample TEXCOORD_0 or TEXCOORD_1 as they say;
//! EXT_mesh_gpu_instancing nodes become one draw per instance. Not
//! yet read: tangent displacements, and tangents for normal maps on the second UV set. On the glTF-Validator corpus 66 of 69 valid files load (the pre-pass,
//! `gltf_prepass.rs`, lifts most limits of the `gltf` crate's parser); the other three are an
//! unknown accessor type and a primitive without POSITION (the parser's remaining limits) and
//! an http buffer URI. All 173 invalid files are refused, by the spec checks of
//! `gltf_checks.rs` or the parser (`tests/gltf.rs` prints both lists).

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Vec3};

use super::{accessor, AssetError};
use crate::scene::anim::{DrawAnim, Rig, RigNode, Skin, SkinVertex};
use crate::scene::{
    AlphaMode, CameraStart, Draw, Effect, ImageData, Material, Mesh, PointLight, SamplerDesc, Scene, Sun, TextureRef,
    Vertex, Wrap,
};

/// The animation clips of a glTF file, by name, for the node animation and skinning that
/// build on them. Keyframes are checked (counts, finite values, increasing times).
pub fn load_clips(path: &Path) -> Result<Vec<crate::assets::animation::Clip>, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let gltf = gltf::Gltf::open(path).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    let buffers = gltf::import_buffers(&gltf.document, path.parent(), gltf.blob.clone())
        .map_err(|e| err(format!("cannot load its buffers: {e}")))?;
    quiet_catch_unwind(|| crate::assets::animation::from_gltf(&gltf.document, &buffers))
        .map_err(|m| err(format!("malformed animation data ({m})")))?
        .map_err(err)
}

/// Extensions a file may *require* and still be drawn correctly (those we read, or those
/// that only add information we can ignore without drawing anything wrong).
const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] =
    &["KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_mesh_quantization"];

/// Loads a glTF file; any error (malformed file, missing buffer, unsupported required
/// extension, bad indices...) names the file. Never panics: the third-party parser runs
/// behind `catch_unwind` as a last guard.
pub fn load(path: &Path) -> Result<Scene, AssetError> {
    match quiet_catch_unwind(|| load_inner(path)) {
        Ok(r) => r,
        Err(msg) => Err(AssetError::new(path, format!("malformed file: the glTF parser crashed on it ({msg})"))),
    }
}

thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `catch_unwind` that keeps the default hook from printing a panic that is about to be
/// turned into an ordinary error (the parser crate panics on some malformed files).
fn quiet_catch_unwind<T>(f: impl FnOnce() -> T + std::panic::UnwindSafe) -> Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            // YAMIDAMA_DEBUG_PANICS=1 shows them anyway, with where they happened.
            if !GUARDED.with(|g| g.get()) || std::env::var_os("YAMIDAMA_DEBUG_PANICS").is_some() {
                default(info);
            }
        }));
    });
    GUARDED.with(|g| g.set(true));
    let r = std::panic::catch_unwind(f);
    GUARDED.with(|g| g.set(false));
    r.map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into())
    })
}

fn load_inner(path: &Path) -> Result<Scene, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let mut bytes = bytes;
    if bytes.starts_with(b"glTF") {
        let length = check_glb(&bytes).map_err(|m| err(format!("not a valid GLB file: {m}")))?;
        if length < bytes.len() {
            log::warn!("{}: {} bytes after the end of the GLB container ignored", path.display(), bytes.len() - length);
            bytes.truncate(length);
        }
    }
    // The spec's rules the parser does not check, on the JSON (the GLB's JSON chunk).
    let json: &[u8] = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        &bytes[20..20 + len]
    } else {
        &bytes
    };
    let text = std::str::from_utf8(json).map(|t| t.trim_start_matches('\u{feff}'));
    // EXT_mesh_gpu_instancing, which the parser does not read: node -> its attribute accessors.
    let mut instancing: HashMap<usize, [Option<usize>; 3]> = HashMap::new();
    if let Ok(mut value) =
        text.map_err(|_| ()).and_then(|t| serde_json::from_str::<serde_json::Value>(t).map_err(|_| ()))
    {
        super::gltf_checks::check(&value).map_err(|m| err(format!("invalid glTF: {m}")))?;
        for (i, n) in value.get("nodes").and_then(|n| n.as_array()).into_iter().flatten().enumerate() {
            if let Some(a) = n.pointer("/extensions/EXT_mesh_gpu_instancing/attributes") {
                let acc = |k: &str| a.get(k).and_then(|v| v.as_u64()).map(|v| v as usize);
                instancing.insert(i, [acc("TRANSLATION"), acc("ROTATION"), acc("SCALE")]);
            }
        }
        let glb = bytes.starts_with(b"glTF");
        let bin = if glb { glb_bin_chunk(&bytes).map(<[u8]>::to_vec) } else { None };
        if glb {
            super::gltf_checks::check_glb_buffers(&value, bin.is_some())
                .map_err(|m| err(format!("invalid glTF: {m}")))?;
        }
        // Valid constructs the parser refuses, rewritten for it (see gltf_prepass.rs); a GLB
        // buffer 0 without uri reaches it only with a binary chunk to stand for.
        if super::gltf_prepass::normalize(&mut value, bin.is_some()) {
            bytes = match (glb, value.as_object()) {
                (true, Some(obj)) => super::gltf_prepass::rebuild_glb(obj, bin.as_deref()),
                _ => serde_json::to_vec(&value).unwrap_or_default(),
            };
        }
    }
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    for ext in gltf.extensions_required() {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext) {
            return Err(err(format!("requires the extension {ext}, which this program does not support")));
        }
    }
    // The parser's accessors unwrap fields the JSON may lack; check those first.
    for (i, image) in gltf.document.as_json().images.iter().enumerate() {
        if image.uri.is_none() && image.buffer_view.is_none() {
            return Err(err(format!("image {i} has neither a uri nor a bufferView")));
        }
    }
    let base = path.parent();
    let buffers = gltf::import_buffers(&gltf.document, base, gltf.blob.clone())
        .map_err(|e| err(format!("cannot load its buffers: {e}")))?;
    // Every image is decoded once, here: one that cannot be (missing, truncated, not the
    // format it claims) makes the file invalid, as the validator counts it. Materials then
    // take their pixels from these.
    // An image in a format other than PNG or JPEG is valid glTF (the validator warns): it is
    // drawn untextured.
    let mut decoded = Vec::new();
    for image in gltf.document.images() {
        let data = match gltf::image::Data::from_source(image.source(), base, &buffers) {
            Ok(d) => Some(d),
            Err(e) => match image_magic(&image.source(), base, &buffers) {
                Some(false) => {
                    log::warn!("{}: image {} is neither PNG nor JPEG; drawn untextured", path.display(), image.index());
                    None
                }
                _ => return Err(err(format!("image {} cannot be decoded: {e}", image.index()))),
            },
        };
        decoded.push(data);
    }
    let mut builder = Builder {
        path,
        doc: &gltf.document,
        instancing,
        decoded,
        buffers: &buffers,
        meshes: Vec::new(),
        draws: Vec::new(),
        images: Vec::new(),
        lights: Vec::new(),
        sun: None,
        camera: None,
        cache: HashMap::new(),
        image_cache: HashMap::new(),
        skipped_modes: 0,
        collision_draws: Vec::new(),
        rig: None,
    };
    let doc = &gltf.document;
    // Images are decoded only when a material uses them; an undecodable image is a warning
    // (the validator counts it as one), not a refusal.
    if doc.skins().next().is_some() || doc.animations().next().is_some() {
        builder.rig = Some(build_rig(doc, &buffers, path).map_err(err)?);
    }
    match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => {
            for node in scene.nodes() {
                builder.visit(&node, Mat4::IDENTITY, 0, false)?;
            }
        }
        // Valid glTF: a file may hold only a library of meshes or materials.
        None => log::warn!("{}: has no scene, so nothing is drawn", path.display()),
    }
    if builder.skipped_modes > 0 {
        log::warn!(
            "{}: {} point or line primitive(s) skipped (only triangles are drawn)",
            path.display(),
            builder.skipped_modes
        );
    }
    let Builder { meshes, draws, images, lights, sun, camera, collision_draws, rig, .. } = builder;
    let camera = camera.unwrap_or_else(|| frame_camera(&meshes, &draws, rig.as_ref()));
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into());
    Ok(Scene {
        name,
        meshes,
        draws,
        images,
        sun: sun.unwrap_or(Sun { direction: Vec3::new(-0.5, 0.75, 0.45).normalize(), color: Vec3::ONE, ambient: 2.0 }),
        camera,
        effects: [Effect::Sky].into_iter().collect(),
        lights,
        spawns: Vec::new(),
        collision_draws,
        triggers: Vec::new(),
        models: Vec::new(),
        rigs: rig.into_iter().collect(),
    })
}

/// The file's node hierarchy in its rest state, its skins and its clips.
fn build_rig(doc: &gltf::Document, buffers: &[gltf::buffer::Data], path: &Path) -> Result<Rig, String> {
    let mut nodes: Vec<RigNode> = doc
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            RigNode {
                parent: None,
                translation: Vec3::from(t),
                rotation: glam::Quat::from_array(r).normalize(),
                scale: Vec3::from(s),
            }
        })
        .collect();
    for n in doc.nodes() {
        for c in n.children() {
            nodes[c.index()].parent = Some(n.index());
        }
    }
    if nodes.iter().any(|n| !(n.translation.is_finite() && n.rotation.is_finite() && n.scale.is_finite())) {
        return Err("a node's transform is not finite".into());
    }
    let mut skins = Vec::new();
    for skin in doc.skins() {
        let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
        if joints.is_empty() {
            return Err(format!("skin {} has no joints", skin.index()));
        }
        let reader = skin.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
        let inverse_bind: Vec<Mat4> = match reader.read_inverse_bind_matrices() {
            Some(m) => m.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
            None => vec![Mat4::IDENTITY; joints.len()],
        };
        if inverse_bind.len() < joints.len() || !inverse_bind.iter().all(|m| m.is_finite()) {
            return Err(format!("skin {}: inverse bind matrices missing or not finite", skin.index()));
        }
        skins.push(Skin { joints, inverse_bind: inverse_bind[..skin.joints().count()].to_vec() });
    }
    let clips = crate::assets::animation::from_gltf(doc, buffers)?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(Rig { name, nodes, skins, clips: std::sync::Arc::new(clips), placement: Mat4::IDENTITY })
}

/// Whether a node's extras hold `"<key>": true`.
fn extras_flag(extras: &gltf::json::Extras, key: &str) -> bool {
    extras
        .as_ref()
        .and_then(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).ok())
        .is_some_and(|v| v.get(key) == Some(&serde_json::Value::Bool(true)))
}

/// Whether an image's bytes start like a PNG or a JPEG (None when they cannot be read).
fn image_magic(source: &gltf::image::Source<'_>, base: Option<&Path>, buffers: &[gltf::buffer::Data]) -> Option<bool> {
    let head: Vec<u8> = match source {
        gltf::image::Source::View { view, .. } => {
            let data = buffers.get(view.buffer().index())?;
            data.0.get(view.offset()..view.offset() + view.length().min(8))?.to_vec()
        }
        gltf::image::Source::Uri { uri, .. } => match super::gltf_prepass::parse_data_uri(uri) {
            Some((_, data)) => data.ok()?,
            None => {
                let mut f = std::fs::File::open(base?.join(uri)).ok()?;
                let mut buf = [0u8; 8];
                let n = std::io::Read::read(&mut f, &mut buf).ok()?;
                buf[..n].to_vec()
            }
        },
    };
    Some(head.starts_with(b"\x89PNG") || head.starts_with(&[0xff, 0xd8, 0xff]))
}

/// The binary chunk of a GLB (checked by `check_glb` first), if it has one.
fn glb_bin_chunk(b: &[u8]) -> Option<&[u8]> {
    let word = |i: usize| b.get(i..i + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize);
    let json_len = word(12)?;
    let at = 20 + json_len;
    let (len, kind) = (word(at)?, word(at + 4)?);
    (kind == 0x004E_4942).then(|| b.get(at + 8..at + 8 + len)).flatten()
}

/// The GLB container's structure (glTF 2.0 spec, "Binary glTF Layout"), checked before the
/// parser sees it: the parser trusts chunk lengths and can panic on a truncated file.
/// Returns the container's length (trailing bytes beyond it are only worth a warning).
fn check_glb(b: &[u8]) -> Result<usize, String> {
    fn word_at(b: &[u8], i: usize) -> Option<u32> {
        b.get(i..i + 4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    }
    let word = |i: usize| word_at(b, i);
    if b.len() < 12 {
        return Err(format!("{} bytes is shorter than the 12-byte header", b.len()));
    }
    let (version, length) = (word(4).unwrap_or(0), word(8).unwrap_or(0) as usize);
    if version != 2 {
        return Err(format!("container version {version}, expected 2"));
    }
    if length > b.len() || length < 12 {
        return Err(format!("header says {length} bytes, the file has {}", b.len()));
    }
    let b = &b[..length];
    let word = |i: usize| word_at(b, i);
    let mut offset = 12;
    let mut chunk = 0;
    while offset < b.len() {
        let (Some(len), Some(kind)) = (word(offset), word(offset + 4)) else {
            return Err(format!("chunk {chunk} header is cut off at byte {offset}"));
        };
        let len = len as usize;
        if !len.is_multiple_of(4) {
            return Err(format!("chunk {chunk} length {len} is not a multiple of 4"));
        }
        if offset + 8 + len > b.len() {
            return Err(format!("chunk {chunk} ({len} bytes) runs past the end of the file"));
        }
        const JSON: u32 = 0x4E4F_534A;
        const BIN: u32 = 0x004E_4942;
        match (chunk, kind) {
            (0, JSON) if len > 0 => {}
            (0, _) => return Err("the first chunk must be a non-empty JSON chunk".into()),
            (1, BIN) => {}
            (_, JSON) => return Err(format!("chunk {chunk} is a second JSON chunk")),
            (c, BIN) if c > 1 => return Err(format!("chunk {chunk} is a second binary chunk")),
            _ => {} // unknown chunks are ignored, as the spec says
        }
        offset += 8 + len;
        chunk += 1;
    }
    if chunk == 0 {
        return Err("no JSON chunk".into());
    }
    Ok(length)
}

/// Deep enough for any real file; a cycle (invalid glTF) would otherwise recurse forever.
const MAX_NODE_DEPTH: usize = 64;

struct Builder<'a> {
    path: &'a Path,
    doc: &'a gltf::Document,
    /// Nodes drawn as several instances (EXT_mesh_gpu_instancing), with their accessors.
    instancing: HashMap<usize, [Option<usize>; 3]>,
    /// Every image of the file, decoded (by glTF image index); None for formats other than
    /// PNG and JPEG.
    decoded: Vec<Option<gltf::image::Data>>,
    buffers: &'a [gltf::buffer::Data],
    meshes: Vec<Mesh>,
    draws: Vec<Draw>,
    images: Vec<ImageData>,
    lights: Vec<PointLight>,
    /// The first directional light, which becomes the sun.
    sun: Option<Sun>,
    /// The first perspective camera in the scene graph, which becomes the start view.
    camera: Option<CameraStart>,
    /// (glTF image index, sRGB) -> index in `images`; None when it could not be decoded.
    image_cache: HashMap<(usize, bool), Option<usize>>,
    /// (mesh index, primitive index, mirrored) -> our mesh, so instances share geometry.
    cache: HashMap<(usize, usize, bool, Option<usize>), usize>,
    skipped_modes: usize,
    collision_draws: Vec<usize>,
    /// The file's rig, when it has skins or animations (draws then get `anim`).
    rig: Option<Rig>,
}

impl Builder<'_> {
    fn err(&self, m: String) -> AssetError {
        AssetError::new(self.path, m)
    }

    /// A vertex attribute must have one entry per position.
    fn per_vertex<T>(&self, what: &str, name: &str, data: Vec<T>, count: usize) -> Result<Vec<T>, AssetError> {
        if data.len() != count {
            return Err(self.err(format!("{what}: {name} has {} entries for {count} positions", data.len())));
        }
        Ok(data)
    }

    /// KHR_lights_punctual: point and spot lights join the scene's lights; the first
    /// directional light becomes the sun (glTF lights point down their node's -Z).
    fn light(&mut self, light: &gltf::khr_lights_punctual::Light<'_>, world: Mat4) {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from(light.color());
        let intensity = light.intensity();
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
        if !(color.is_finite() && intensity.is_finite() && position.is_finite()) {
            log::warn!("{}: light {} has non-finite values; ignored", self.path.display(), light.index());
            return;
        }
        let radius =
            light.range().filter(|r| r.is_finite() && *r > 0.0).unwrap_or_else(|| PointLight::radius_for(intensity));
        match light.kind() {
            Kind::Directional => {
                if self.sun.is_none() {
                    self.sun = Some(Sun { direction: -direction, color, ambient: 1.0 });
                }
            }
            Kind::Point => self.lights.push(PointLight { position, color, intensity, radius, spot: None }),
            Kind::Spot { inner_cone_angle, outer_cone_angle } => self.lights.push(PointLight {
                position,
                color,
                intensity,
                radius,
                spot: Some((direction, inner_cone_angle.cos(), outer_cone_angle.cos())),
            }),
        }
    }

    fn material(&mut self, m: &gltf::Material<'_>) -> Material {
        let pbr = m.pbr_metallic_roughness();
        let c = pbr.base_color_factor();
        let clamp01 = |x: f32| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
        Material {
            base_color: Vec3::new(clamp01(c[0]), clamp01(c[1]), clamp01(c[2])),
            metallic: clamp01(pbr.metallic_factor()),
            roughness: clamp01(pbr.roughness_factor()),
            occlusion: m
                .occlusion_texture()
                .map(|t| t.strength())
                .filter(|s| s.is_finite())
                .unwrap_or(1.0)
                .clamp(0.0, 1.0),
            occlusion_texture: m.occlusion_texture().and_then(|t| self.texture(&t.texture(), t.tex_coord(), false)),
            base_color_texture: pbr.base_color_texture().and_then(|t| self.texture(&t.texture(), t.tex_coord(), true)),
            metallic_roughness_texture: pbr
                .metallic_roughness_texture()
                .and_then(|t| self.texture(&t.texture(), t.tex_coord(), false)),
            double_sided: m.double_sided(),
            emissive: {
                let e = Vec3::from(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
                if e.is_finite() {
                    e.max(Vec3::ZERO)
                } else {
                    Vec3::ZERO
                }
            },
            emissive_texture: m.emissive_texture().and_then(|t| self.texture(&t.texture(), t.tex_coord(), true)),
            unlit: m.unlit(),
            normal_scale: m.normal_texture().map(|t| t.scale()).filter(|s| s.is_finite()).unwrap_or(1.0),
            normal_texture: m.normal_texture().and_then(|t| self.texture(&t.texture(), t.tex_coord(), false)),
            alpha_mode: match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask(clamp01(m.alpha_cutoff().unwrap_or(0.5))),
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            alpha: clamp01(c[3]),
        }
    }

    /// The texture's image, decoded once per (image, colour space). An image that cannot be
    /// decoded is a warning and the material goes untextured (the validator's verdict too).
    fn texture(&mut self, t: &gltf::Texture<'_>, tex_coord: u32, srgb: bool) -> Option<TextureRef> {
        if tex_coord > 1 {
            log::warn!(
                "{}: texture {} uses TEXCOORD_{tex_coord}; only sets 0 and 1 are read",
                self.path.display(),
                t.index()
            );
            return None;
        }
        let image = t.source()?; // a texture without a source (allowed by extensions) draws untextured
        let key = (image.index(), srgb);
        let index = match self.image_cache.get(&key) {
            Some(i) => *i,
            None => {
                let decoded = self
                    .decoded
                    .get(image.index())
                    .and_then(Option::as_ref)
                    .ok_or_else(|| "not a PNG or JPEG image".to_string())
                    .and_then(|d| {
                        let rgba8 = to_rgba8(d).ok_or_else(|| "pixel data is shorter than its size".to_string())?;
                        Ok(ImageData {
                            name: image.name().map(str::to_owned).unwrap_or_else(|| format!("image {}", image.index())),
                            width: d.width,
                            height: d.height,
                            rgba8,
                            srgb,
                        })
                    });
                let i = match decoded {
                    Ok(data) if data.width > 0 && data.height > 0 => {
                        self.images.push(data);
                        Some(self.images.len() - 1)
                    }
                    Ok(_) => None,
                    Err(e) => {
                        log::warn!(
                            "{}: image {} cannot be decoded ({e}); drawn untextured",
                            self.path.display(),
                            image.index()
                        );
                        None
                    }
                };
                self.image_cache.insert(key, i);
                i
            }
        }?;
        Some(TextureRef { image: index, sampler: sampler_desc(&t.sampler()), tex_coord: tex_coord as u8 })
    }

    fn visit(&mut self, node: &gltf::Node<'_>, parent: Mat4, depth: usize, collision: bool) -> Result<(), AssetError> {
        if depth > MAX_NODE_DEPTH {
            return Err(self.err(format!("node hierarchy deeper than {MAX_NODE_DEPTH} (a cycle?)")));
        }
        let collision = collision || extras_flag(node.extras(), "collision");
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(self.err(format!("node {} has a non-finite transform", node.index())));
        }
        if let Some(light) = node.light() {
            self.light(&light, world);
        }
        if let (Some(camera), None) = (node.camera(), self.camera) {
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                let eye = world.transform_point3(Vec3::ZERO);
                let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
                let fov = p.yfov().to_degrees();
                if eye.is_finite() && fov.is_finite() && fov > 1.0 && fov < 179.0 {
                    self.camera = Some(CameraStart { position: eye, target: eye + forward, fov_y_degrees: fov });
                }
            }
        }
        if let Some(mesh) = node.mesh() {
            let instanced = self.instancing.contains_key(&node.index());
            for instance in self.instances(node.index())? {
                self.mesh_node(node, &mesh, world * instance, collision, instanced)?;
            }
        }
        for child in node.children() {
            self.visit(&child, world, depth + 1, collision)?;
        }
        Ok(())
    }

    /// EXT_mesh_gpu_instancing: one transform per instance (identity for ordinary nodes).
    /// Instances become draws of their own, sharing the mesh.
    fn instances(&self, node: usize) -> Result<Vec<Mat4>, AssetError> {
        let Some(attrs) = self.instancing.get(&node) else { return Ok(vec![Mat4::IDENTITY]) };
        let read = |i: Option<usize>, name: &str| -> Result<Option<Vec<[f32; 4]>>, AssetError> {
            let Some(acc) = i.and_then(|i| self.doc.accessors().nth(i)) else { return Ok(None) };
            let e = |m: String| self.err(format!("node {node}: EXT_mesh_gpu_instancing {name} {m}"));
            let v: Vec<[f32; 4]> = if name == "ROTATION" {
                accessor::read_f32::<4>(&acc, self.buffers).map_err(e)?
            } else {
                accessor::read_f32::<3>(&acc, self.buffers)
                    .map_err(e)?
                    .into_iter()
                    .map(|[x, y, z]| [x, y, z, 0.0])
                    .collect()
            };
            Ok(Some(v))
        };
        let (t, r, s) = (read(attrs[0], "TRANSLATION")?, read(attrs[1], "ROTATION")?, read(attrs[2], "SCALE")?);
        let count = [&t, &r, &s].iter().filter_map(|a| a.as_ref().map(Vec::len)).max().unwrap_or(1);
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let tr = t.as_ref().and_then(|v| v.get(i)).map_or(Vec3::ZERO, |v| Vec3::new(v[0], v[1], v[2]));
            let ro = r
                .as_ref()
                .and_then(|v| v.get(i))
                .map_or(glam::Quat::IDENTITY, |v| glam::Quat::from_array(*v).normalize());
            let sc = s.as_ref().and_then(|v| v.get(i)).map_or(Vec3::ONE, |v| Vec3::new(v[0], v[1], v[2]));
            let m = Mat4::from_scale_rotation_translation(sc, ro, tr);
            if !m.is_finite() {
                return Err(self.err(format!("node {node}: instance {i} has a non-finite transform")));
            }
            out.push(m);
        }
        Ok(out)
    }

    /// The draws of one mesh node (or one instance of it) at `world`.
    /// (Instances do not follow node animation: their draws keep the transform made here.)
    fn mesh_node(
        &mut self,
        node: &gltf::Node<'_>,
        mesh: &gltf::Mesh<'_>,
        world: Mat4,
        collision: bool,
        instanced: bool,
    ) -> Result<(), AssetError> {
        // A skinned mesh ignores its node's transform: the joints place it.
        let skin = node.skin().filter(|_| self.rig.is_some());
        let skin_joints = skin.as_ref().map(|s| s.joints().count());
        // A mirroring transform flips triangle winding; build the mesh with it flipped back.
        let mirrored = skin.is_none() && world.determinant() < 0.0;
        let anim = self.rig.as_ref().filter(|_| !instanced || skin.is_some()).map(|_| DrawAnim {
            rig: 0,
            node: node.index(),
            skin: skin.as_ref().map(|s| s.index()),
        });
        let transform = if skin.is_some() { Mat4::IDENTITY } else { world };
        // Morph weights when no animation drives them: the node's, else the mesh's.
        let default_weights: Vec<f32> = node.weights().or(mesh.weights()).map(<[f32]>::to_vec).unwrap_or_default();
        for prim in mesh.primitives() {
            let key = (mesh.index(), prim.index(), mirrored, skin_joints);
            let index = match self.cache.get(&key) {
                Some(i) => Some(*i),
                None => {
                    let m = self.primitive(mesh, &prim, mirrored, skin_joints)?;
                    m.map(|m| {
                        self.meshes.push(m);
                        self.cache.insert(key, self.meshes.len() - 1);
                        self.meshes.len() - 1
                    })
                }
            };
            if let Some(mesh_index) = index {
                let targets = self.meshes[mesh_index].morph_targets.len();
                let mut morph_weights = default_weights.clone();
                morph_weights.resize(targets, 0.0);
                for w in &mut morph_weights {
                    if !w.is_finite() {
                        *w = 0.0;
                    }
                }
                let material = self.material(&prim.material());
                if collision {
                    self.collision_draws.push(self.draws.len());
                }
                self.draws.push(Draw { anim, mesh: mesh_index, transform, material, morph_weights });
            }
        }
        Ok(())
    }

    /// Our mesh for one primitive, or None for primitives we do not draw (points, lines, or
    /// no positions).
    fn primitive(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        prim: &gltf::Primitive<'_>,
        mirrored: bool,
        skin_joints: Option<usize>,
    ) -> Result<Option<Mesh>, AssetError> {
        use gltf::mesh::Mode;
        let what = format!("mesh {} primitive {}", mesh.index(), prim.index());
        let mode = prim.mode();
        if matches!(mode, Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            self.skipped_modes += 1;
            return Ok(None);
        }
        let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else { return Ok(None) };
        // Attributes in any component type (KHR_mesh_quantization), normalized or not.
        let read3 = |acc: &gltf::Accessor<'_>, name: &str| {
            accessor::read_f32::<3>(acc, self.buffers).map_err(|m| self.err(format!("{what}: {name} {m}")))
        };
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        let positions: Vec<[f32; 3]> = read3(&pos_acc, "POSITION")?;
        if positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(self.err(format!("{what}: POSITION holds NaN or infinity")));
        }
        let normals: Option<Vec<[f32; 3]>> = match prim.get(&gltf::Semantic::Normals) {
            Some(acc) => {
                let n = read3(&acc, "NORMAL")?;
                Some(self.per_vertex(&what, "NORMAL", n, positions.len())?)
            }
            None => None,
        };
        // TEXCOORD_0 in any of its allowed types (float, or normalized u8/u16); a count that
        // does not match the positions is an error, no UVs means (0, 0) everywhere.
        let uvs: Vec<[f32; 2]> = match prim.get(&gltf::Semantic::TexCoords(0)) {
            Some(acc) => {
                let t = accessor::read_f32::<2>(&acc, self.buffers)
                    .map_err(|m| self.err(format!("{what}: TEXCOORD_0 {m}")))?;
                let uv = self.per_vertex(&what, "TEXCOORD_0", t, positions.len())?;
                uv.into_iter().map(|[u, v]| if u.is_finite() && v.is_finite() { [u, v] } else { [0.0, 0.0] }).collect()
            }
            None => vec![[0.0, 0.0]; positions.len()],
        };
        // TEXCOORD_1 the same way; without it, the second set repeats the first.
        let uvs1: Vec<[f32; 2]> = match prim.get(&gltf::Semantic::TexCoords(1)) {
            Some(acc) => {
                let t = accessor::read_f32::<2>(&acc, self.buffers)
                    .map_err(|m| self.err(format!("{what}: TEXCOORD_1 {m}")))?;
                let uv = self.per_vertex(&what, "TEXCOORD_1", t, positions.len())?;
                uv.into_iter().map(|[u, v]| if u.is_finite() && v.is_finite() { [u, v] } else { [0.0, 0.0] }).collect()
            }
            None => uvs.clone(),
        };
        let colors: Vec<[f32; 4]> = match reader.read_colors(0) {
            Some(c) => {
                let c = self.per_vertex(&what, "COLOR_0", c.into_rgba_f32().collect(), positions.len())?;
                c.into_iter().map(|c| c.map(|x| if x.is_finite() { x.clamp(0.0, 1.0) } else { 1.0 })).collect()
            }
            None => vec![[1.0; 4]; positions.len()],
        };
        let list: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        if let Some(bad) = list.iter().find(|i| **i as usize >= positions.len()) {
            return Err(self.err(format!("{what}: index {bad} is out of range ({} vertices)", positions.len())));
        }
        let mut triangles = to_triangle_list(mode, &list);
        if mirrored {
            for t in triangles.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
        // Supplied tangents are used as given (mirrored UVs keep their w); only with normals,
        // since flat shading re-creates the vertices.
        let tangents: Option<Vec<[f32; 4]>> = match (&normals, prim.get(&gltf::Semantic::Tangents)) {
            (Some(_), Some(acc)) => {
                let t: Vec<[f32; 4]> = accessor::read_f32::<4>(&acc, self.buffers).unwrap_or_default();
                // Quantized tangents come back unnormalised; w keeps only its sign.
                let t: Vec<[f32; 4]> = t
                    .into_iter()
                    .map(|[x, y, z, w]| {
                        let v = Vec3::new(x, y, z).normalize_or_zero();
                        [v.x, v.y, v.z, if w < 0.0 { -1.0 } else { 1.0 }]
                    })
                    .collect();
                (t.len() == positions.len() && t.iter().all(|t| t[..3] != [0.0; 3] && t.iter().all(|x| x.is_finite())))
                    .then_some(t)
            }
            _ => None,
        };
        // Joints and weights, for a mesh drawn with a skin: weights normalised to sum to 1,
        // every weighted joint inside the skin.
        let skin: Vec<SkinVertex> = match (skin_joints, reader.read_joints(0), reader.read_weights(0)) {
            (Some(joints), Some(j), Some(w)) => {
                let j: Vec<[u16; 4]> = self.per_vertex(&what, "JOINTS_0", j.into_u16().collect(), positions.len())?;
                let w: Vec<[f32; 4]> = self.per_vertex(&what, "WEIGHTS_0", w.into_f32().collect(), positions.len())?;
                let mut out = Vec::with_capacity(j.len());
                for (j, w) in j.into_iter().zip(w) {
                    let sum: f32 = w.iter().sum();
                    let weights = if sum.is_finite() && sum > 1e-6 && w.iter().all(|x| *x >= 0.0) {
                        w.map(|x| x / sum)
                    } else {
                        [1.0, 0.0, 0.0, 0.0]
                    };
                    if let Some(bad) = (0..4).find(|k| weights[*k] > 0.0 && j[*k] as usize >= joints) {
                        return Err(self.err(format!("{what}: JOINTS_0 names joint {} of a skin of {joints}", j[bad])));
                    }
                    // Unweighted slots may hold any index: point them at joint 0.
                    let joints = [0, 1, 2, 3].map(|k| if weights[k] > 0.0 { j[k] } else { 0 });
                    out.push(SkinVertex { joints, weights });
                }
                out
            }
            _ => Vec::new(),
        };
        let name = format!("{} #{}", mesh.name().unwrap_or("mesh"), prim.index());
        let flat = normals.is_none();
        let mut m = match normals {
            Some(n) => Mesh {
                name,
                vertices: positions
                    .iter()
                    .zip(&n)
                    .zip(&uvs)
                    .zip(&colors)
                    .zip(&uvs1)
                    .map(|((((p, n), uv), c), uv1)| Vertex {
                        position: *p,
                        normal: safe_normal(*n),
                        uv: *uv,
                        uv1: *uv1,
                        color: *c,
                        tangent: [1.0, 0.0, 0.0, 1.0],
                    })
                    .collect(),
                indices: triangles.clone(),
                skin: Vec::new(),
                morph_targets: Vec::new(),
            },
            None => flat_shaded(name, &positions, [&uvs, &uvs1], &colors, &triangles),
        };
        // Flat shading gives each triangle corner its own vertex, in triangle order.
        let expand = |v: Vec<[f32; 3]>| if flat { triangles.iter().map(|i| v[*i as usize]).collect() } else { v };
        for (t, target) in prim.morph_targets().enumerate() {
            let p: Vec<[f32; 3]> = match target.positions() {
                Some(acc) => {
                    let name = format!("target {t} POSITION");
                    self.per_vertex(&what, &name, read3(&acc, &name)?, positions.len())?
                }
                None => vec![[0.0; 3]; positions.len()],
            };
            let n: Vec<[f32; 3]> = match target.normals() {
                Some(acc) => {
                    let name = format!("target {t} NORMAL");
                    self.per_vertex(&what, &name, read3(&acc, &name)?, positions.len())?
                }
                None => vec![[0.0; 3]; positions.len()],
            };
            if p.iter().chain(&n).flatten().any(|x| !x.is_finite()) {
                return Err(self.err(format!("{what}: morph target {t} holds NaN or infinity")));
            }
            m.morph_targets.push(crate::scene::MorphTarget { positions: expand(p), normals: expand(n) });
        }
        if !skin.is_empty() {
            m.skin = if flat { triangles.iter().map(|i| skin[*i as usize]).collect() } else { skin };
        }
        match tangents {
            Some(t) => {
                for (v, t) in m.vertices.iter_mut().zip(t) {
                    v.tangent = t;
                }
            }
            None => crate::scene::tangents::generate(&mut m),
        }
        Ok(Some(m))
    }
}

fn safe_normal(n: [f32; 3]) -> [f32; 3] {
    let v = Vec3::from(n);
    if v.is_finite() && v.length_squared() > 1e-12 {
        v.normalize().to_array()
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Strips and fans to a plain triangle list, keeping every triangle counter-clockwise.
pub fn to_triangle_list(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    use gltf::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (2..idx.len())
            .flat_map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] })
            .collect(),
        Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

/// No NORMAL attribute: the spec asks for flat normals, so every triangle gets its own three
/// vertices with the face normal.
fn flat_shaded(
    name: String,
    positions: &[[f32; 3]],
    uvs: [&[[f32; 2]]; 2],
    colors: &[[f32; 4]],
    triangles: &[u32],
) -> Mesh {
    let mut m = Mesh { name, ..Default::default() };
    for t in triangles.chunks_exact(3) {
        let p = |i: u32| Vec3::from(positions[i as usize]);
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        let n = safe_normal(n.to_array());
        for i in t {
            m.indices.push(m.vertices.len() as u32);
            let i = *i as usize;
            m.vertices.push(Vertex {
                position: positions[i],
                normal: n,
                uv: uvs[0][i],
                uv1: uvs[1][i],
                color: colors[i],
                tangent: [1.0, 0.0, 0.0, 1.0],
            });
        }
    }
    m
}

fn sampler_desc(s: &gltf::texture::Sampler<'_>) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let (min_linear, mip_linear) = match s.min_filter() {
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
        // Unset: the viewer picks; trilinear looks best.
        Some(MinFilter::LinearMipmapLinear) | None => (true, Some(true)),
    };
    SamplerDesc {
        mag_linear: !matches!(s.mag_filter(), Some(MagFilter::Nearest)),
        min_linear,
        mip_linear,
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
    }
}

/// Converts any glTF image format to RGBA8 (16-bit and float channels are scaled down).
fn to_rgba8(d: &gltf::image::Data) -> Option<Vec<u8>> {
    use gltf::image::Format as F;
    let n = (d.width as usize).checked_mul(d.height as usize)?;
    let px = &d.pixels;
    let u16_at = |i: usize| u16::from_le_bytes([px[2 * i], px[2 * i + 1]]);
    let f32_at = |i: usize| f32::from_le_bytes([px[4 * i], px[4 * i + 1], px[4 * i + 2], px[4 * i + 3]]);
    let (channels, size) = match d.format {
        F::R8 => (1, 1),
        F::R8G8 => (2, 1),
        F::R8G8B8 => (3, 1),
        F::R8G8B8A8 => (4, 1),
        F::R16 => (1, 2),
        F::R16G16 => (2, 2),
        F::R16G16B16 => (3, 2),
        F::R16G16B16A16 => (4, 2),
        F::R32G32B32FLOAT => (3, 4),
        F::R32G32B32A32FLOAT => (4, 4),
    };
    if px.len() < n * channels * size {
        return None;
    }
    let mut out = vec![255u8; n * 4];
    for i in 0..n {
        for c in 0..channels {
            let k = i * channels + c;
            out[i * 4 + c] = match size {
                1 => px[k],
                2 => (u16_at(k) >> 8) as u8,
                _ => (f32_at(k).clamp(0.0, 1.0) * 255.0 + 0.5) as u8,
            };
        }
        if channels < 3 {
            // Grey (and grey + alpha): spread the first channel to RGB.
            let g = out[i * 4];
            out[i * 4 + 1] = g;
            out[i * 4 + 2] = g;
            if channels == 2 {
                out[i * 4 + 3] = px[(i * 2 + 1) * size + size - 1];
            }
        }
    }
    Some(out)
}

/// A camera that sees the whole model: in front of and above the bounds' centre, far enough
/// for the bounding sphere to fit the vertical field of view.
/// A camera that frames the draws as they appear in the first frame: skinned meshes posed by
/// their joints' rest transforms (their mesh space alone may be rotated or scaled away).
fn frame_camera(meshes: &[Mesh], draws: &[Draw], rig: Option<&Rig>) -> CameraStart {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let world = rig.map(|r| r.world(&crate::assets::animation::Pose::new()));
    for d in draws {
        let mesh = &meshes[d.mesh];
        let joints = match (rig, &world, d.anim.and_then(|a| a.skin)) {
            (Some(r), Some(w), Some(s)) if mesh.skin.len() == mesh.vertices.len() => Some(r.joint_matrices(s, w)),
            _ => None,
        };
        for (i, v) in mesh.vertices.iter().enumerate() {
            let m = match &joints {
                Some(j) => {
                    let sv = &mesh.skin[i];
                    (0..4).fold(Mat4::ZERO, |acc, k| {
                        acc + *j.get(sv.joints[k] as usize).unwrap_or(&Mat4::IDENTITY) * sv.weights[k]
                    })
                }
                None => d.transform,
            };
            let p = m.transform_point3(Vec3::from(v.position));
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    }
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let fov_y_degrees = 45.0f32;
    let distance = radius / (fov_y_degrees.to_radians() * 0.5).sin() * 1.1;
    let dir = Vec3::new(0.35, 0.35, 1.0).normalize();
    CameraStart { position: centre + dir * distance, target: centre, fov_y_degrees }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gltf::mesh::Mode;

    #[test]
    fn strips_and_fans_become_ccw_triangles() {
        assert_eq!(to_triangle_list(Mode::TriangleStrip, &[0, 1, 2, 3, 4]), vec![0, 1, 2, 2, 1, 3, 2, 3, 4]);
        assert_eq!(to_triangle_list(Mode::TriangleFan, &[0, 1, 2, 3]), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(to_triangle_list(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
        assert!(to_triangle_list(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn flat_normals_face_out_of_ccw_triangles() {
        let m = flat_shaded(
            "t".into(),
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [&[[0.0; 2]; 3], &[[0.0; 2]; 3]],
            &[[1.0; 4]; 3],
            &[0, 1, 2],
        );
        assert_eq!(m.vertices.len(), 3);
        assert!(m.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    }
}
