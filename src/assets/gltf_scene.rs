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
//! accessors: `accessor.rs`); textures sample TEXCOORD_0 or TEXCOORD_1 as they say, through
//! their KHR_texture_transform, and take EXT_texture_webp's image when it decodes
//! (`gltf_texture_ext.rs`); EXT_mesh_gpu_instancing nodes become one draw per instance. Not
//! yet read: tangent displacements, and tangents for normal maps on the second UV set.
//!
//! A file is refused exactly when the official validator reports an error in what this
//! loader reads (docs/robustness.md; `gltf_checks/`, held by
//! `tests/gltf_validator_agreement.rs`); an optional extension it does not implement is
//! named in a warning. On the glTF-Validator corpus 68 of 69 valid files load (the other
//! names an http URI), and every invalid one is refused but one whose only errors are in
//! extensions nothing here implements.
//!
//! Files from strangers: every size and count the file states is checked against what it
//! holds, or a budget, before it is paid for (`gltf_io.rs` lists the budgets): buffers and
//! images are read only from the asset's own folder and only as far as needed, each distinct
//! image is decoded once after its header's size is checked, the hierarchy must be a forest,
//! meshes and draws are budgeted before they are built, and indices stay below their vertex
//! count. Every refusal is one line naming the file and the field (`tests/gltf_hostile.rs`).

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Vec3};

use super::gltf_texture_ext::{self, Slot, TextureExtensions};
use super::{accessor, gltf_io, AssetError};
use crate::scene::anim::{DrawAnim, Rig, RigNode, Skin, SkinVertex};
use crate::scene::{
    AlphaMode, CameraStart, Draw, Effect, ImageData, Material, Mesh, PointLight, SamplerDesc, Scene, Sun, TextureRef,
    UvTransform, Vertex, Wrap,
};

/// The animation clips of a glTF file, by name, for the node animation and skinning that
/// build on them. Keyframes are checked (counts, finite values, increasing times). The file
/// goes through the same checks and bounded reader as `load`.
pub fn load_clips(path: &Path) -> Result<Vec<crate::assets::animation::Clip>, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let parsed = match quiet_catch_unwind(|| parse(path)) {
        Ok(r) => r?,
        Err(msg) => return Err(err(format!("malformed file: the glTF parser crashed on it ({msg})"))),
    };
    quiet_catch_unwind(|| crate::assets::animation::from_gltf(&parsed.doc, &parsed.buffers))
        .map_err(|m| err(format!("malformed animation data ({m})")))?
        .map_err(err)
}

/// Extensions a file may *require* and still be drawn correctly: those the loader reads
/// (one list, `gltf_checks::extensions::IMPLEMENTED`; the pre-pass takes the ones the parser
/// does not know off `extensionsRequired` before the parser sees them).
const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = super::gltf_checks::extensions::IMPLEMENTED;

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

/// A glTF file checked and parsed, with its buffers read.
struct Parsed {
    doc: gltf::Document,
    buffers: Vec<gltf::buffer::Data>,
    folder: gltf_io::Folder,
    /// EXT_mesh_gpu_instancing, which the parser does not read: node -> its attribute accessors.
    instancing: HashMap<usize, [Option<usize>; 3]>,
    /// KHR_texture_transform and EXT_texture_webp, which it does not read either.
    texture_ext: TextureExtensions,
    /// Bytes the file really holds: itself and its external buffers.
    bytes_held: u64,
}

/// Reads, checks and parses a glTF or GLB file and reads its buffers, every cost checked
/// against what the file holds or a budget (`gltf_io.rs`) before it is paid.
fn parse(path: &Path) -> Result<Parsed, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let bytes = gltf_io::read_main(path).map_err(err)?;
    let glb = bytes.starts_with(b"glTF");
    let (json, bin): (&[u8], Option<&[u8]>) = if glb {
        let length = check_glb(&bytes).map_err(|m| err(format!("not a valid GLB file: {m}")))?;
        if length < bytes.len() {
            log::warn!("{}: {} bytes after the end of the GLB container ignored", path.display(), bytes.len() - length);
        }
        let b = &bytes[..length];
        let len = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
        (&b[20..20 + len], glb_bin_chunk(b))
    } else {
        (&bytes, None)
    };
    if json.len() as u64 > gltf_io::MAX_JSON_BYTES {
        return Err(err(format!(
            "its JSON is {}, above the {} budget",
            gltf_io::human(json.len() as u64),
            gltf_io::human(gltf_io::MAX_JSON_BYTES)
        )));
    }
    let values = gltf_io::json_values(json);
    if values > gltf_io::MAX_JSON_VALUES {
        return Err(err(format!(
            "its JSON holds about {values} values, above the budget of {}",
            gltf_io::MAX_JSON_VALUES
        )));
    }
    let text =
        std::str::from_utf8(json).map_err(|e| err(format!("not a valid glTF file: its JSON is not UTF-8 ({e})")))?;
    if text.starts_with('\u{feff}') {
        return Err(err("not a valid glTF file: its JSON starts with a byte order mark, which glTF forbids".into()));
    }
    let mut value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    // Indices written as floats (`1.0`) become integers first, so that every check below and
    // the parser see the same indices.
    super::gltf_prepass::integral_floats_to_integers(&mut value);
    if glb {
        super::gltf_checks::check_glb_buffers(&value, bin.is_some()).map_err(err)?;
    }
    // The binary chunk stands for buffer 0 only when the file leaves that one without a uri.
    let first = value.get("buffers").and_then(|b| b.get(0));
    let bin = bin.filter(|_| first.is_some_and(|b| b.get("uri").is_none()));
    // What the file asks for without holding it, before anything else looks at its counts.
    super::gltf_checks::check_budgets(&value, bin.is_some()).map_err(err)?;
    super::gltf_checks::check(&value).map_err(err)?;
    let mut instancing: HashMap<usize, [Option<usize>; 3]> = HashMap::new();
    for (i, n) in value.get("nodes").and_then(|n| n.as_array()).into_iter().flatten().enumerate() {
        if let Some(a) = n.pointer("/extensions/EXT_mesh_gpu_instancing/attributes") {
            let acc = |k: &str| a.get(k).and_then(|v| v.as_u64()).map(|v| v as usize);
            instancing.insert(i, [acc("TRANSLATION"), acc("ROTATION"), acc("SCALE")]);
        }
    }
    let texture_ext = gltf_texture_ext::read(&value).map_err(err)?;
    // Valid constructs the parser refuses, rewritten for it (see gltf_prepass.rs). The parser
    // gets the JSON alone: buffers, the binary chunk included, are read here.
    for note in super::gltf_prepass::normalize(&mut value) {
        log::warn!("{}: {note}", path.display());
    }
    let json = serde_json::to_vec(&value).map_err(|e| err(format!("cannot re-encode its JSON: {e}")))?;
    let gltf = gltf::Gltf::from_slice(&json).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    drop(json);
    for ext in gltf.extensions_required() {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext) {
            return Err(err(format!("requires the extension {ext}, which this program does not support")));
        }
    }
    // Optional extensions this program does not implement: drawn without them, said so.
    for ext in super::gltf_checks::extensions::unimplemented(&value) {
        log::warn!(
            "{}: uses the extension {ext}, which this program does not implement; drawn without it",
            path.display()
        );
    }
    let folder = gltf_io::Folder::of(path).map_err(err)?;
    let buffers = gltf_io::load_buffers(&gltf.document, &folder, bin).map_err(err)?;
    // What the accessors hold (the normalized JSON's buffers are the ones just read).
    let views: Vec<&[u8]> = buffers.iter().map(|b| b.0.as_slice()).collect();
    super::gltf_checks::data::check(&value, &views, bin.is_some()).map_err(err)?;
    drop(value);
    let external: u64 = gltf
        .document
        .buffers()
        .filter(|b| matches!(b.source(), gltf::buffer::Source::Uri(u) if !u.starts_with("data:")))
        .map(|b| b.length() as u64)
        .sum();
    Ok(Parsed {
        doc: gltf.document,
        buffers,
        folder,
        instancing,
        texture_ext,
        bytes_held: bytes.len() as u64 + external,
    })
}

fn load_inner(path: &Path) -> Result<Scene, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let Parsed { doc, buffers, folder, instancing, texture_ext, bytes_held } = parse(path)?;
    // The parser's accessors unwrap fields the JSON may lack; check those first.
    for (i, image) in doc.as_json().images.iter().enumerate() {
        if image.uri.is_none() && image.buffer_view.is_none() {
            return Err(err(format!("images[{i}] has neither a uri nor a bufferView")));
        }
        if image.buffer_view.is_some() && image.mime_type.is_none() {
            return Err(err(format!("images[{i}].mimeType is missing, which an image in a bufferView needs")));
        }
    }
    // Every distinct image source is decoded once, here: one that cannot be (missing,
    // truncated, not the format it claims, too large) makes the file invalid, as the
    // validator counts it; a WebP the decoder cannot read is the exception (the validator does
    // not look inside WebP data), left to the texture's fallback. Materials then take their
    // pixels from these. An image in a format other than PNG, JPEG or WebP is valid glTF (the
    // validator warns): it is drawn untextured.
    let images = gltf_io::decode_images(&doc, &folder, &buffers).map_err(err)?;
    for (i, why) in &images.unreadable {
        log::warn!("{}: images[{i}]: {why}; its textures use their fallback or draw untextured", path.display());
    }
    for (i, s) in images.source_of.iter().enumerate() {
        if images.sources[*s].is_none() && !images.unreadable.iter().any(|(u, _)| images.source_of[*u] == *s) {
            log::warn!("{}: images[{i}] is neither PNG, JPEG nor WebP; drawn untextured", path.display());
        }
    }
    let decoded = images.sources.iter().map(Option::is_some).collect();
    let mut builder = Builder {
        path,
        doc: &doc,
        instancing,
        texture_ext,
        decoded,
        image_bytes: images.bytes,
        images_src: images,
        scene_bytes: 0,
        scene_budget: gltf_io::scene_budget(bytes_held),
        drawn_vertices: 0,
        drawn_indices: 0,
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
    let doc = &doc;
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
    /// Texture transforms by material slot, and WebP sources by texture.
    texture_ext: TextureExtensions,
    /// Per image source: whether it decoded (a format we read). Kept apart from `images_src`,
    /// whose pixels move out when first used.
    decoded: Vec<bool>,
    /// Every distinct image source of the file, decoded; each is moved into `images` by the
    /// first texture that uses it.
    images_src: gltf_io::Images,
    /// Decoded image bytes held, against `gltf_io::MAX_IMAGE_BYTES` (a second copy for the
    /// other colour space counts too).
    image_bytes: u64,
    /// Mesh bytes built so far, and the most the file may make us build.
    scene_bytes: u64,
    scene_budget: u64,
    /// Vertices over all draws so far, against `gltf_io::MAX_DRAWN_VERTICES`.
    drawn_vertices: u64,
    /// Indices over all draws so far, against `gltf_io::MAX_DRAWN_INDICES`.
    drawn_indices: u64,
    buffers: &'a [gltf::buffer::Data],
    meshes: Vec<Mesh>,
    draws: Vec<Draw>,
    images: Vec<ImageData>,
    lights: Vec<PointLight>,
    /// The first directional light, which becomes the sun.
    sun: Option<Sun>,
    /// The first perspective camera in the scene graph, which becomes the start view.
    camera: Option<CameraStart>,
    /// (image source, sRGB) -> index in `images`; None when it is not PNG, JPEG or WebP.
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

    /// Counts `bytes` more of the scene against its budget (see `gltf_io::scene_budget`),
    /// before they are allocated.
    fn charge(&mut self, bytes: u64, what: impl FnOnce() -> String) -> Result<(), AssetError> {
        self.scene_bytes = self.scene_bytes.saturating_add(bytes);
        if self.scene_bytes > self.scene_budget {
            return Err(self.err(format!(
                "{}: the meshes built would take more than the {} this file's size allows",
                what(),
                gltf_io::human(self.scene_budget)
            )));
        }
        Ok(())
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

    fn material(&mut self, m: &gltf::Material<'_>) -> Result<Material, AssetError> {
        let pbr = m.pbr_metallic_roughness();
        let c = pbr.base_color_factor();
        let clamp01 = |x: f32| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
        let occlusion_texture = match m.occlusion_texture() {
            Some(t) => self.texture(&t.texture(), t.tex_coord(), false, (m.index(), Slot::Occlusion))?,
            None => None,
        };
        let base_color_texture = match pbr.base_color_texture() {
            Some(t) => self.texture(&t.texture(), t.tex_coord(), true, (m.index(), Slot::BaseColor))?,
            None => None,
        };
        let metallic_roughness_texture = match pbr.metallic_roughness_texture() {
            Some(t) => self.texture(&t.texture(), t.tex_coord(), false, (m.index(), Slot::MetallicRoughness))?,
            None => None,
        };
        let emissive_texture = match m.emissive_texture() {
            Some(t) => self.texture(&t.texture(), t.tex_coord(), true, (m.index(), Slot::Emissive))?,
            None => None,
        };
        let normal_texture = match m.normal_texture() {
            Some(t) => self.texture(&t.texture(), t.tex_coord(), false, (m.index(), Slot::Normal))?,
            None => None,
        };
        Ok(Material {
            base_color: Vec3::new(clamp01(c[0]), clamp01(c[1]), clamp01(c[2])),
            metallic: clamp01(pbr.metallic_factor()),
            roughness: clamp01(pbr.roughness_factor()),
            occlusion: m
                .occlusion_texture()
                .map(|t| t.strength())
                .filter(|s| s.is_finite())
                .unwrap_or(1.0)
                .clamp(0.0, 1.0),
            occlusion_texture,
            base_color_texture,
            metallic_roughness_texture,
            double_sided: m.double_sided(),
            emissive: {
                let e = Vec3::from(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
                if e.is_finite() {
                    e.max(Vec3::ZERO)
                } else {
                    Vec3::ZERO
                }
            },
            emissive_texture,
            unlit: m.unlit(),
            normal_scale: m.normal_texture().map(|t| t.scale()).filter(|s| s.is_finite()).unwrap_or(1.0),
            normal_texture,
            alpha_mode: match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask(clamp01(m.alpha_cutoff().unwrap_or(0.5))),
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            alpha: clamp01(c[3]),
        })
    }

    /// The texture's image: one per (image source, colour space), whichever glTF images
    /// name that source. EXT_texture_webp's image is taken when it decoded, else the core
    /// `source`; a texture left with neither (or with an image in another format than PNG,
    /// JPEG or WebP) draws untextured. KHR_texture_transform's `texCoord` replaces the
    /// textureInfo's. `slot` names the material (None for the default material) and its slot.
    fn texture(
        &mut self,
        t: &gltf::Texture<'_>,
        tex_coord: u32,
        srgb: bool,
        slot: (Option<usize>, Slot),
    ) -> Result<Option<TextureRef>, AssetError> {
        let ext = slot.0.and_then(|material| self.texture_ext.transform(material, slot.1));
        let tex_coord = match ext.and_then(|e| e.tex_coord) {
            Some(set) => set.min(u32::MAX as u64) as u32,
            None => tex_coord,
        };
        if tex_coord > 1 {
            log::warn!(
                "{}: texture {} uses TEXCOORD_{tex_coord}; only sets 0 and 1 are read",
                self.path.display(),
                t.index()
            );
            return Ok(None);
        }
        let webp = self.texture_ext.webp_source(t.index()).and_then(|i| self.doc.images().nth(i));
        let webp = webp.filter(|i| self.images_src.source_of.get(i.index()).is_some_and(|s| self.decoded[*s]));
        // A texture without a source (allowed by extensions) draws untextured.
        let Some(image) = webp.or_else(|| t.source()) else { return Ok(None) };
        let Some(&source) = self.images_src.source_of.get(image.index()) else { return Ok(None) };
        let key = (source, srgb);
        let index = match self.image_cache.get(&key) {
            Some(i) => *i,
            None => {
                let name = match image.name() {
                    Some(n) => format!("{}: images[{}] '{n}'", self.path.display(), image.index()),
                    None => format!("{}: images[{}]", self.path.display(), image.index()),
                };
                // The same pixels in the other colour space: a copy, within the budget.
                let other = self.image_cache.get(&(source, !srgb)).copied();
                let data = match other {
                    Some(Some(i)) => {
                        let (width, height) = (self.images[i].width, self.images[i].height);
                        let bytes = self.images[i].rgba8.len() as u64;
                        if self.image_bytes + bytes > gltf_io::MAX_IMAGE_BYTES {
                            return Err(self.err(format!(
                                "images[{}]: used both as colour and as data, its copy takes the decoded images above the {} budget",
                                image.index(),
                                gltf_io::human(gltf_io::MAX_IMAGE_BYTES)
                            )));
                        }
                        self.image_bytes += bytes;
                        Some(ImageData { name, width, height, rgba8: self.images[i].rgba8.clone(), srgb })
                    }
                    Some(None) => None,
                    None => self.images_src.sources.get_mut(source).and_then(Option::take).map(|d| ImageData {
                        name,
                        width: d.width,
                        height: d.height,
                        rgba8: d.rgba8,
                        srgb,
                    }),
                };
                let i = data.map(|d| {
                    self.images.push(d);
                    self.images.len() - 1
                });
                self.image_cache.insert(key, i);
                i
            }
        };
        Ok(index.map(|index| TextureRef {
            image: index,
            sampler: sampler_desc(&t.sampler()),
            tex_coord: tex_coord as u8,
            transform: ext.map(|e| e.transform).unwrap_or(UvTransform::IDENTITY),
        }))
    }

    fn visit(&mut self, node: &gltf::Node<'_>, parent: Mat4, depth: usize, collision: bool) -> Result<(), AssetError> {
        if depth > MAX_NODE_DEPTH {
            return Err(
                self.err(format!("nodes[{}]: the node hierarchy is deeper than {MAX_NODE_DEPTH} levels", node.index()))
            );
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
            for instance in self.instances(node.index(), mesh.primitives().len())? {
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
    /// The draw budget is checked first, from the accessors' counts, before any is read.
    fn instances(&self, node: usize, primitives: usize) -> Result<Vec<Mat4>, AssetError> {
        let Some(attrs) = self.instancing.get(&node) else { return Ok(vec![Mat4::IDENTITY]) };
        let declared = attrs.iter().flatten().filter_map(|i| self.doc.accessors().nth(*i)).map(|a| a.count()).max();
        let draws = declared.unwrap_or(1).saturating_mul(primitives);
        if self.draws.len().saturating_add(draws) > gltf_io::MAX_DRAWS {
            return Err(self.err(format!(
                "nodes[{node}].extensions.EXT_mesh_gpu_instancing: {} instances of {primitives} primitive(s) take the scene above {} draws",
                declared.unwrap_or(1),
                gltf_io::MAX_DRAWS
            )));
        }
        // The indices those draws would take, from the primitives' accessor counts (three per
        // triangle, as built): a few bytes of instancing must not multiply a mesh's triangles
        // past the budget before anything is read.
        let per_instance: u64 = self.doc.nodes().nth(node).and_then(|n| n.mesh()).map_or(0, |mesh| {
            mesh.primitives()
                .map(|p| {
                    use gltf::mesh::Mode;
                    let count =
                        p.indices().or_else(|| p.get(&gltf::Semantic::Positions)).map_or(0, |a| a.count() as u64);
                    match p.mode() {
                        Mode::Triangles => count / 3 * 3,
                        Mode::TriangleStrip | Mode::TriangleFan => count.saturating_sub(2).saturating_mul(3),
                        _ => 0,
                    }
                })
                .fold(0u64, u64::saturating_add)
        });
        let instances = declared.unwrap_or(1) as u64;
        if self.drawn_indices.saturating_add(per_instance.saturating_mul(instances)) > gltf_io::MAX_DRAWN_INDICES {
            return Err(self.err(format!(
                "nodes[{node}].extensions.EXT_mesh_gpu_instancing: {instances} instances of {per_instance} indices take the scene above {} drawn indices",
                gltf_io::MAX_DRAWN_INDICES
            )));
        }
        let read = |i: Option<usize>, name: &str| -> Result<Option<Vec<[f32; 4]>>, AssetError> {
            let Some(acc) = i.and_then(|i| self.doc.accessors().nth(i)) else { return Ok(None) };
            let e = |m: String| {
                self.err(format!("nodes[{node}].extensions.EXT_mesh_gpu_instancing.attributes.{name}: {m}"))
            };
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
                return Err(self.err(format!("nodes[{node}]: instance {i} has a non-finite transform")));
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
                if self.draws.len() >= gltf_io::MAX_DRAWS {
                    return Err(self.err(format!(
                        "nodes[{}]: the hierarchy and its meshes take the scene above {} draws",
                        node.index(),
                        gltf_io::MAX_DRAWS
                    )));
                }
                let what =
                    || format!("nodes[{}] (meshes[{}].primitives[{}])", node.index(), mesh.index(), prim.index());
                self.drawn_vertices += self.meshes[mesh_index].vertices.len() as u64;
                if self.drawn_vertices > gltf_io::MAX_DRAWN_VERTICES {
                    return Err(self.err(format!(
                        "{}: the scene would draw more than {} vertices (meshes repeated by the hierarchy or instancing)",
                        what(),
                        gltf_io::MAX_DRAWN_VERTICES
                    )));
                }
                self.drawn_indices += self.meshes[mesh_index].indices.len() as u64;
                if self.drawn_indices > gltf_io::MAX_DRAWN_INDICES {
                    return Err(self.err(format!(
                        "{}: the scene would draw more than {} indices (meshes repeated by the hierarchy or instancing)",
                        what(),
                        gltf_io::MAX_DRAWN_INDICES
                    )));
                }
                self.charge(std::mem::size_of::<Draw>() as u64 + 4 * targets as u64, what)?;
                let mut morph_weights = default_weights.clone();
                morph_weights.resize(targets, 0.0);
                for w in &mut morph_weights {
                    if !w.is_finite() {
                        *w = 0.0;
                    }
                }
                let material = self.material(&prim.material())?;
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
        let what = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        let mode = prim.mode();
        if matches!(mode, Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            self.skipped_modes += 1;
            return Ok(None);
        }
        let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else { return Ok(None) };
        // What this mesh will take, from the accessors' counts, before any is read: vertices
        // (one per triangle corner when flat shaded), indices, morph targets, skin data.
        let positions_count = pos_acc.count() as u64;
        let index_count = prim.indices().map_or(positions_count, |a| a.count() as u64);
        let corners = match mode {
            Mode::TriangleStrip | Mode::TriangleFan => index_count.saturating_sub(2).saturating_mul(3),
            _ => index_count / 3 * 3,
        };
        let vertex_count = if prim.get(&gltf::Semantic::Normals).is_some() { positions_count } else { corners };
        let per_vertex = std::mem::size_of::<Vertex>() as u64
            + 24 * prim.morph_targets().count() as u64
            + if skin_joints.is_some() { std::mem::size_of::<SkinVertex>() as u64 } else { 0 };
        let estimate = vertex_count.saturating_mul(per_vertex).saturating_add(corners.saturating_mul(4));
        self.charge(estimate, || what.clone())?;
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
        // Every index names a vertex the primitive has (the GPU would read past them).
        if let Some((at, bad)) = list.iter().enumerate().find(|(_, i)| **i as usize >= positions.len()) {
            let accessor = prim.indices().map_or(String::new(), |a| format!(" (accessors[{}])", a.index()));
            return Err(self.err(format!(
                "{what}.indices{accessor}: index {bad} at position {at} is not below the vertex count {}",
                positions.len()
            )));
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

/// A camera that sees the whole model: in front of and above the bounds' centre, far enough
/// for the bounding sphere to fit the vertical field of view.
/// A camera that frames the draws as they appear in the first frame: skinned meshes posed by
/// their joints' rest transforms (their mesh space alone may be rotated or scaled away).
/// Every vertex of every draw is transformed, unless a mesh shared by very many draws makes
/// that too much work; draws then contribute their mesh's transformed bounding box (skinned
/// ones still every vertex, once per mesh and skin, since their node does not place them).
fn frame_camera(meshes: &[Mesh], draws: &[Draw], rig: Option<&Rig>) -> CameraStart {
    const EXACT_WORK: usize = 1 << 25;
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let world = rig.map(|r| r.world(&crate::assets::animation::Pose::new()));
    let work: usize = draws.iter().map(|d| meshes[d.mesh].vertices.len()).sum();
    let mut mesh_bounds: HashMap<usize, Option<(Vec3, Vec3)>> = HashMap::new();
    let mut skinned_done = std::collections::HashSet::new();
    for d in draws {
        let mesh = &meshes[d.mesh];
        let joints = match (rig, &world, d.anim.and_then(|a| a.skin)) {
            (Some(r), Some(w), Some(s)) if mesh.skin.len() == mesh.vertices.len() => Some((s, r.joint_matrices(s, w))),
            _ => None,
        };
        if work > EXACT_WORK {
            match &joints {
                Some((s, _)) if !skinned_done.insert((d.mesh, *s)) => continue,
                Some(_) => {}
                None => {
                    if let Some((a, b)) = *mesh_bounds.entry(d.mesh).or_insert_with(|| mesh.bounds()) {
                        for k in 0..8 {
                            let corner = Vec3::new(
                                if k & 1 == 0 { a.x } else { b.x },
                                if k & 2 == 0 { a.y } else { b.y },
                                if k & 4 == 0 { a.z } else { b.z },
                            );
                            let p = d.transform.transform_point3(corner);
                            if p.is_finite() {
                                lo = lo.min(p);
                                hi = hi.max(p);
                            }
                        }
                    }
                    continue;
                }
            }
        }
        let joints = joints.map(|(_, j)| j);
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
    // In f64: finite f32 bounds may lie up to 2^128 apart, and already a box of 1e20 has a
    // squared diagonal past f32::MAX (an infinite radius, a camera at infinity; the fuzzer
    // found it: fuzz/regressions/gltf).
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let fov_y_degrees = 45.0f32;
    let distance = radius / (f64::from(fov_y_degrees).to_radians() * 0.5).sin() * 1.1;
    let dir = glam::DVec3::new(0.35, 0.35, 1.0).normalize();
    let (position, target) = ((centre + dir * distance).as_vec3(), centre.as_vec3());
    if position.is_finite() && target.is_finite() {
        CameraStart { position, target, fov_y_degrees }
    } else {
        // Bounds near f32::MAX: no f32 camera stands far enough back; frame the origin.
        CameraStart { position: Vec3::new(0.35, 0.35, 1.0).normalize() * 4.0, target: Vec3::ZERO, fov_y_degrees }
    }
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
