//! What a scene is to the renderer: meshes, draws with materials, images, a sun, a starting
//! camera, lights, spawns and triggers, animated rigs, and the effects it asks for; the
//! built-in demo scene and meshes made in code. Nothing here reads a file: loading scenes
//! (`Scene::load`, scene files, glTF) is `assets`' work, which builds these types, so the
//! dependency goes one way (`assets` -> `scene` -> `anim`).

pub mod demo;
pub mod meshgen;
pub mod placing;
pub mod tangents;

use std::collections::BTreeSet;

use glam::{Mat4, Vec3};

use crate::anim::{Animated, DrawAnim, Rig, SkinVertex};

/// Effects a scene can ask for. The renderer creates passes and targets only for those the
/// scene lists; the passes every frame needs (G-buffer, lighting, tonemap) are not effects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Effect {
    /// The sky gradient behind geometry (without it, empty pixels are black).
    Sky,
    /// Fast approximate anti-aliasing after tonemapping.
    Fxaa,
    /// The sun's shadow map (variance shadow maps by default; `--set shadow_filter`).
    Shadows,
    /// Bloom: bright light spilling over its surroundings (`--set bloom=...`).
    Bloom,
    /// Image-based lighting from the sky: reflections by roughness and diffuse irradiance.
    Ibl,
    /// Flames and embers over fire lights, dust, sparks: translucent, in the forward pass.
    Particles,
}

impl Effect {
    pub const ALL: &'static [Effect] =
        &[Effect::Sky, Effect::Fxaa, Effect::Shadows, Effect::Bloom, Effect::Ibl, Effect::Particles];

    pub fn name(self) -> &'static str {
        match self {
            Effect::Sky => "sky",
            Effect::Fxaa => "fxaa",
            Effect::Shadows => "shadows",
            Effect::Bloom => "bloom",
            Effect::Ibl => "ibl",
            Effect::Particles => "particles",
        }
    }

    pub fn parse(s: &str) -> Option<Effect> {
        Effect::ALL.iter().copied().find(|e| e.name() == s)
    }
}

pub type Effects = BTreeSet<Effect>;

/// One vertex as the G-buffer pass reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// First texture coordinate set (glTF TEXCOORD_0): (0, 0) is the image's top left.
    pub uv: [f32; 2],
    /// Second set (TEXCOORD_1), a copy of the first when the mesh has none. Right after `uv`:
    /// the G-buffer pass reads both as one vec4.
    pub uv1: [f32; 2],
    /// Linear RGBA vertex colour (glTF COLOR_0), multiplying the base colour; white if absent.
    pub color: [f32; 4],
    /// Tangent (xyz) and bitangent sign (w), glTF/MikkTSpace convention: the bitangent is
    /// cross(normal, tangent) * w.
    pub tangent: [f32; 4],
}

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    /// Joints and weights per vertex for skinned meshes; empty for the others.
    pub skin: Vec<SkinVertex>,
    /// Morph targets: per target, a displacement per vertex.
    pub morph_targets: Vec<MorphTarget>,
}

impl Mesh {
    /// Bounds (min, max) of the finite vertex positions, or None when there are none.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for v in &self.vertices {
            let p = Vec3::from_array(v.position);
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}

/// One morph target of a mesh (glTF `targets`): displacements added, scaled by the target's
/// weight, to each vertex's position and normal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    pub positions: Vec<[f32; 3]>,
    /// Zeros when the target does not move normals.
    pub normals: Vec<[f32; 3]>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Linear RGB; multiplies the base colour texture.
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    /// Strength of `occlusion_texture` (glTF occlusionTexture.strength); no effect without one.
    pub occlusion: f32,
    /// sRGB colour texture (RGB) with its sampler.
    pub base_color_texture: Option<TextureRef>,
    /// Linear texture: G = roughness, B = metallic (glTF's packing); multiplies the factors.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Draw both faces (no back-face culling); the back face is lit with the flipped normal.
    pub double_sided: bool,
    /// Emitted radiance, linear RGB (glTF emissiveFactor times KHR_materials_emissive_strength).
    pub emissive: Vec3,
    /// sRGB texture multiplying `emissive`.
    pub emissive_texture: Option<TextureRef>,
    /// KHR_materials_unlit: shown as its base colour, untouched by lights.
    pub unlit: bool,
    /// Tangent-space normal map (linear), and the scale on its X and Y.
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f32,
    /// Ambient occlusion in the texture's R channel (linear), blended in by `occlusion`
    /// (glTF's occlusion strength: 0 ignores the map, 1 applies it fully).
    pub occlusion_texture: Option<TextureRef>,
    /// glTF alphaMode, with the base colour's alpha (factor; the texture's and the vertex
    /// colour's alpha multiply it in the shader).
    pub alpha_mode: AlphaMode,
    pub alpha: f32,
}

/// How a material's alpha is used. The deferred G-buffer cannot blend: `Blend` is drawn as
/// screen-door transparency (a stable 4x4 ordered dither of the coverage) until the forward
/// pass for translucent surfaces exists.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    Opaque,
    /// Fragments with alpha below the cutoff are discarded.
    Mask(f32),
    Blend,
}

impl Material {
    /// The textures a material samples, in set 2's binding order.
    pub fn textures(&self) -> [Option<TextureRef>; 5] {
        [
            self.base_color_texture,
            self.metallic_roughness_texture,
            self.emissive_texture,
            self.normal_texture,
            self.occlusion_texture,
        ]
    }

    pub fn textures_mut(&mut self) -> [&mut Option<TextureRef>; 5] {
        [
            &mut self.base_color_texture,
            &mut self.metallic_roughness_texture,
            &mut self.emissive_texture,
            &mut self.normal_texture,
            &mut self.occlusion_texture,
        ]
    }
}

/// How a texture is filtered and wrapped (glTF sampler semantics).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub mag_linear: bool,
    pub min_linear: bool,
    /// Filter between mip levels (None: use only level 0).
    pub mip_linear: Option<bool>,
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        SamplerDesc {
            mag_linear: true,
            min_linear: true,
            mip_linear: Some(true),
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// A texture a material uses: an index into `Scene::images`, and how to sample it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureRef {
    pub image: usize,
    pub sampler: SamplerDesc,
    /// Which UV set it is sampled with: 0 (TEXCOORD_0) or 1 (TEXCOORD_1).
    pub tex_coord: u8,
    /// What is done to that UV set before sampling (glTF KHR_texture_transform).
    pub transform: UvTransform,
}

/// An affine map of texture coordinates: `u' = rows[0] . (u, v, 1)`, `v' = rows[1] . (u, v, 1)`
/// (glTF's KHR_texture_transform). Always finite: the loader refuses anything else. Compared
/// and hashed by bits, so that equal transforms share a material set.
#[derive(Clone, Copy, Debug)]
pub struct UvTransform {
    pub rows: [[f32; 3]; 2],
}

impl UvTransform {
    pub const IDENTITY: UvTransform = UvTransform { rows: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] };

    /// KHR_texture_transform's `offset`, `rotation` (radians) and `scale`, applied as the
    /// extension orders them: scale, then rotation, then offset (T * R * S). The rotation
    /// turns UVs counter-clockwise as seen in UV space, whose v axis points down: the matrix
    /// [[cos, sin], [-sin, cos]] (row-major), which is what the Khronos sample models and
    /// viewers use (the GLSL listing in the extension's text has the transpose, a known
    /// erratum). Computed in f64; None if the result is not finite in f32.
    pub fn from_offset_rotation_scale(offset: [f64; 2], rotation: f64, scale: [f64; 2]) -> Option<UvTransform> {
        let (s, c) = rotation.sin_cos();
        let rows = [[c * scale[0], s * scale[1], offset[0]], [-s * scale[0], c * scale[1], offset[1]]]
            // (+ 0.0 turns -0.0 into 0.0, so that a written zero is still the identity.)
            .map(|r| r.map(|x| x as f32 + 0.0));
        rows.iter().flatten().all(|x| x.is_finite()).then_some(UvTransform { rows })
    }

    pub fn is_identity(&self) -> bool {
        *self == UvTransform::IDENTITY
    }

    fn bits(&self) -> [[u32; 3]; 2] {
        self.rows.map(|r| r.map(f32::to_bits))
    }
}

impl PartialEq for UvTransform {
    fn eq(&self, other: &Self) -> bool {
        self.bits() == other.bits()
    }
}

impl Eq for UvTransform {}

impl std::hash::Hash for UvTransform {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.bits().hash(state);
    }
}

/// Decoded pixels, RGBA8, row-major from the top.
#[derive(Clone, Debug)]
pub struct ImageData {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
    /// Colour data (decode sRGB on sampling) rather than numbers.
    pub srgb: bool,
}

impl Material {
    pub fn dielectric(base_color: Vec3, roughness: f32) -> Material {
        Material { base_color, metallic: 0.0, roughness, ..Material::default() }
    }
    pub fn metal(base_color: Vec3, roughness: f32) -> Material {
        Material { base_color, metallic: 1.0, roughness, ..Material::default() }
    }
}

impl Default for Material {
    /// glTF's default material: white, fully metallic and rough, untextured.
    fn default() -> Self {
        Material {
            base_color: Vec3::ONE,
            metallic: 1.0,
            roughness: 1.0,
            occlusion: 1.0,
            base_color_texture: None,
            metallic_roughness_texture: None,
            double_sided: false,
            emissive: Vec3::ZERO,
            emissive_texture: None,
            unlit: false,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            alpha_mode: AlphaMode::Opaque,
            alpha: 1.0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Draw {
    pub mesh: usize,
    /// Model matrix (the rest pose's, for animated draws).
    pub transform: Mat4,
    pub material: Material,
    /// For draws that move with a rig: which, from which node, with which skin.
    pub anim: Option<DrawAnim>,
    /// Weights of the mesh's morph targets when no animation sets them (glTF node or mesh
    /// `weights`, zeros otherwise); empty for meshes without targets.
    pub morph_weights: Vec<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit vector pointing towards the sun (or moon).
    pub direction: Vec3,
    pub color: Vec3,
    pub ambient: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraStart {
    pub position: Vec3,
    pub target: Vec3,
    pub fov_y_degrees: f32,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub draws: Vec<Draw>,
    /// Images the materials' textures point into.
    pub images: Vec<ImageData>,
    pub sun: Sun,
    pub camera: CameraStart,
    pub effects: Effects,
    /// Point lights the scene adds (the tiled lighting pass draws them; issue 4).
    pub lights: Vec<PointLight>,
    pub spawns: Vec<SpawnPoint>,
    /// Draws that are level geometry to collide with (glTF node extras `"collision": true`,
    /// inherited by a node's children), as indices into `draws`.
    pub collision_draws: Vec<usize>,
    /// Named trigger volumes (scene files' `[[trigger]]`).
    pub triggers: Vec<Trigger>,
    /// Animated models (node hierarchies with skins and clips) the draws' `anim` point into.
    pub rigs: Vec<Rig>,
    /// Each model a scene file placed (or the game added), in order: which draws and rigs are
    /// its, so the game can move a gate or hide a picked-up potion.
    pub models: Vec<PlacedModel>,
}

/// One placement of a model file in a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedModel {
    /// The file's name without its folder (`gate.glb`).
    pub file: String,
    pub placement: Mat4,
    pub draws: std::ops::Range<usize>,
    pub rigs: std::ops::Range<usize>,
    /// Where its meshes and images start in the scene (shared by placements of one file).
    pub mesh_base: usize,
    pub image_base: usize,
}

/// An axis-aligned box the game watches (entering the boss arena, say).
#[derive(Clone, Debug, PartialEq)]
pub struct Trigger {
    pub name: String,
    pub center: Vec3,
    pub half_extents: Vec3,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    /// Linear RGB.
    pub color: Vec3,
    pub intensity: f32,
    /// Beyond this distance the light contributes exactly nothing.
    pub radius: f32,
    /// For spot lights: (unit direction the light points in, cos inner angle, cos outer angle).
    pub spot: Option<(Vec3, f32, f32)>,
}

impl PointLight {
    /// A radius for a light without one (glTF's `range` is optional): where its inverse-square
    /// falloff drops below 1/256 of the intensity at 1 m, at least 1 m.
    pub fn radius_for(intensity: f32) -> f32 {
        (intensity.max(0.0) * 256.0).sqrt().max(1.0)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpawnPoint {
    pub name: String,
    pub position: Vec3,
    pub yaw_degrees: f32,
}

impl Scene {
    /// A scene with nothing in it but its name, sun, camera and effects: where the built-in
    /// scene and the loaders start.
    pub fn empty(name: String, sun: Sun, camera: CameraStart, effects: Effects) -> Scene {
        Scene {
            name,
            meshes: Vec::new(),
            draws: Vec::new(),
            images: Vec::new(),
            sun,
            camera,
            effects,
            lights: Vec::new(),
            spawns: Vec::new(),
            collision_draws: Vec::new(),
            triggers: Vec::new(),
            rigs: Vec::new(),
            models: Vec::new(),
        }
    }
}

impl Animated for Scene {
    fn rigs(&self) -> &[Rig] {
        &self.rigs
    }

    fn animated_draws(&self) -> Vec<(usize, DrawAnim)> {
        self.draws.iter().enumerate().filter_map(|(i, d)| d.anim.map(|a| (i, a))).collect()
    }
}
