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
//!
//! The loader's parts: `parse.rs` (reading, checking and parsing the file; `glb.rs`, the binary
//! container), `nodes.rs` (the node hierarchy: transforms, lights, cameras, instancing, draws),
//! `primitives.rs` (mesh primitives into meshes), `materials.rs` (materials, textures and
//! samplers), `rig.rs` (skins, the rest hierarchy and the clips, for `anim`) and `framing.rs`
//! (the camera when the file has none).

mod framing;
mod glb;
mod materials;
mod nodes;
mod parse;
mod primitives;
mod rig;

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Vec3};

use super::gltf_texture_ext::TextureExtensions;
use super::{gltf_io, AssetError};
use crate::anim::{Clip, Rig};
use crate::scene::{CameraStart, Draw, Effect, ImageData, Mesh, PointLight, Scene, Sun};
use parse::{parse, quiet_catch_unwind, Parsed};

/// The animation clips of a glTF file, by name, for the node animation and skinning that
/// build on them. Keyframes are checked (counts, finite values, increasing times). The file
/// goes through the same checks and bounded reader as `load`.
pub fn load_clips(path: &Path) -> Result<Vec<Clip>, AssetError> {
    let err = |m: String| AssetError::new(path, m);
    let parsed = match quiet_catch_unwind(|| parse(path)) {
        Ok(r) => r?,
        Err(msg) => return Err(err(format!("malformed file: the glTF parser crashed on it ({msg})"))),
    };
    quiet_catch_unwind(|| rig::clips(&parsed.doc, &parsed.buffers))
        .map_err(|m| err(format!("malformed animation data ({m})")))?
        .map_err(err)
}

/// Loads a glTF file; any error (malformed file, missing buffer, unsupported required
/// extension, bad indices...) names the file. Never panics: the third-party parser runs
/// behind `catch_unwind` as a last guard.
pub fn load(path: &Path) -> Result<Scene, AssetError> {
    match quiet_catch_unwind(|| load_inner(path)) {
        Ok(r) => r,
        Err(msg) => Err(AssetError::new(path, format!("malformed file: the glTF parser crashed on it ({msg})"))),
    }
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
        builder.rig = Some(rig::build_rig(doc, &buffers, path).map_err(err)?);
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
    let camera = camera.unwrap_or_else(|| framing::frame_camera(&meshes, &draws, rig.as_ref()));
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into());
    let sun = sun.unwrap_or(Sun { direction: Vec3::new(-0.5, 0.75, 0.45).normalize(), color: Vec3::ONE, ambient: 2.0 });
    Ok(Scene {
        meshes,
        draws,
        images,
        lights,
        collision_draws,
        rigs: rig.into_iter().collect(),
        ..Scene::empty(name, sun, camera, [Effect::Sky].into_iter().collect())
    })
}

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
    /// (mesh index, primitive index, mirrored, skin joint count) -> our mesh, so instances
    /// share geometry.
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
}
