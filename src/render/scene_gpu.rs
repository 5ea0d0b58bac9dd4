//! The scene on the GPU: one vertex buffer, one index buffer, the textures with their mips
//! and samplers, one material set per distinct combination of textures (with their UV
//! transforms), and the draw list.

use std::sync::Arc;

use ash::vk;

use std::collections::HashMap;

use super::shared_constants::{DRAW_FLAG_UV_TRANSFORM, MATERIAL_TEXTURES};
use crate::scene::{SamplerDesc, Scene, TextureRef, Vertex, Wrap};
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::resources::{Buffer, BufferDesc, Image, Sampler};
use crate::vk::{Gpu, VkError, VkResult};

const FS: vk::ShaderStageFlags = vk::ShaderStageFlags::FRAGMENT;
const TEXTURE: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 2 (per material) of gbuffer.frag: one set per distinct combination of material
/// textures (with their transforms) is made from this table; the G-buffer pass's layout names
/// the same table (identically defined layouts are compatible).
pub const MATERIAL_BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, TEXTURE, FS, "base_color_tex"),
    BindingDesc::new(1, TEXTURE, FS, "metallic_roughness_tex"),
    BindingDesc::new(2, TEXTURE, FS, "emissive_tex"),
    BindingDesc::new(3, TEXTURE, FS, "normal_tex"),
    BindingDesc::new(4, TEXTURE, FS, "occlusion_tex"),
    // The textures' KHR_texture_transform (`MaterialUvTransforms`).
    BindingDesc::new(5, vk::DescriptorType::UNIFORM_BUFFER, FS, "uv_transforms"),
];

/// Push constants of one G-buffer draw (`Draw` in include/draw.glsl): 128 bytes, std430,
/// the most every Vulkan device guarantees.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawPush {
    pub model: [f32; 16],
    pub base_color: [f32; 4],
    /// x: metallic, y: roughness, z: 1 for unlit materials, w: normal-map scale.
    pub material: [f32; 4],
    /// rgb: emitted radiance; w: packed flags, an integer stored as a float (exact below
    /// 2^24): bits 0-4 = material texture i samples TEXCOORD_1; bits 5-6 = alpha mode (0
    /// opaque, 1 mask, 2 blend); bits 7-14 = alpha cutoff x 255; bits 15-22 = base alpha x 255;
    /// bit 23 (`DRAW_FLAG_UV_TRANSFORM`) = the material's textures have UV transforms.
    pub emissive: [f32; 4],
    /// x: the draw's first joint in the frame's joint palette (skinned draws); for morphed
    /// draws y: the first displacement minus the draw's vertex offset (wrapping, so that
    /// gl_VertexIndex + y is the vertex's displacement), z: vertices per target, w: first
    /// weight << 8 | number of targets.
    pub skin: [u32; 4],
}

impl DrawPush {
    pub fn as_bytes(&self) -> &[u8] {
        // SAFETY: repr(C), 4-byte fields only, no padding.
        unsafe { std::slice::from_raw_parts((self as *const Self).cast::<u8>(), std::mem::size_of::<Self>()) }
    }
}

/// Set 2 binding 5 (`MaterialUvTransforms` in include/gbuffer_fragment.glsl, std140): each
/// material texture's KHR_texture_transform as two rows of a 2x3 affine map, in binding
/// order; the fourth float of each row is padding.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialUvTransforms {
    pub rows: [[f32; 4]; 2 * MATERIAL_TEXTURES as usize],
}

impl MaterialUvTransforms {
    /// The transforms of a material's textures (identity for an absent texture).
    pub fn of(textures: &[Option<TextureRef>; MATERIAL_TEXTURES as usize]) -> MaterialUvTransforms {
        let mut rows = [[0.0; 4]; 2 * MATERIAL_TEXTURES as usize];
        for (i, t) in textures.iter().enumerate() {
            let m = t.map(|t| t.transform).unwrap_or(crate::scene::UvTransform::IDENTITY);
            for (r, row) in m.rows.iter().enumerate() {
                rows[2 * i + r] = [row[0], row[1], row[2], 0.0];
            }
        }
        MaterialUvTransforms { rows }
    }

    fn as_bytes(&self) -> &[u8] {
        // SAFETY: repr(C) f32 data without padding.
        unsafe { std::slice::from_raw_parts((self as *const Self).cast::<u8>(), std::mem::size_of::<Self>()) }
    }
}

/// Morph targets drawn per mesh (the weight index shares 24 bits with it in `DrawPush`).
pub const MAX_MORPH_TARGETS: usize = 255;

pub struct GpuDraw {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    pub push: DrawPush,
    /// Set 2: the material's textures.
    pub material_set: vk::DescriptorSet,
    pub double_sided: bool,
    /// Index of the scene draw this came from (animation updates `push.model` through it).
    pub scene_draw: usize,
    /// For skinned draws: byte offsets of the mesh in the vertex and skin buffers (they are
    /// bound per draw, with `vertex_offset` 0).
    pub skinned: Option<(u64, u64)>,
    /// The mesh's bounds in its own space, for culling; None (always drawn) for skinned and
    /// morphed draws, whose vertices move.
    pub local_bounds: Option<(glam::Vec3, glam::Vec3)>,
}

pub struct SceneGpu {
    pub vertices: Buffer,
    pub indices: Buffer,
    /// Joints and weights of the skinned meshes (only when the scene has any).
    pub skin_vertices: Option<Buffer>,
    /// Morph displacements, two vec4 (position, normal) per vertex per target, target-major
    /// within each mesh (only when the scene has morph targets).
    pub morph_deltas: Option<Buffer>,
    /// (GPU draw, first weight, default weights) of every morphed draw.
    pub morph_draws: Vec<(usize, usize, Vec<f32>)>,
    /// Weights over all morphed draws.
    pub morph_weight_count: usize,
    pub draws: Vec<GpuDraw>,
    /// Static draws merged into fewer draws (`static_batching=on`; empty off).
    pub batches: super::static_batches::StaticBatches,
    pub triangle_count: u64,
    /// Scene images, then the two 1x1 white defaults.
    _textures: Vec<Image>,
    _samplers: Vec<Sampler>,
    _material_layout: DescriptorSetLayout,
    _material_pool: Option<DescriptorPool>,
    /// Every material set's `MaterialUvTransforms`, one aligned block per set.
    _uv_transforms: Option<Buffer>,
}

fn sampler_info(d: &SamplerDesc) -> vk::SamplerCreateInfo<'static> {
    let filter = |linear| if linear { vk::Filter::LINEAR } else { vk::Filter::NEAREST };
    let wrap = |w| match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
    };
    vk::SamplerCreateInfo::default()
        .mag_filter(filter(d.mag_linear))
        .min_filter(filter(d.min_linear))
        .mipmap_mode(if d.mip_linear == Some(true) {
            vk::SamplerMipmapMode::LINEAR
        } else {
            vk::SamplerMipmapMode::NEAREST
        })
        .address_mode_u(wrap(d.wrap_u))
        .address_mode_v(wrap(d.wrap_v))
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .min_lod(0.0)
        // No mip filtering in glTF terms means level 0 only.
        .max_lod(if d.mip_linear.is_some() { vk::LOD_CLAMP_NONE } else { 0.0 })
}

/// `DrawPush::emissive.w`: which textures use the second UV set, the alpha mode, and whether
/// any texture has a UV transform (without, the shader never reads the transforms).
fn draw_flags(m: &crate::scene::Material) -> u32 {
    use crate::scene::AlphaMode;
    let uv1: u32 =
        m.textures().iter().enumerate().filter(|(_, t)| t.is_some_and(|t| t.tex_coord == 1)).map(|(i, _)| 1 << i).sum();
    let transformed = m.textures().iter().flatten().any(|t| !t.transform.is_identity());
    let transform = if transformed { DRAW_FLAG_UV_TRANSFORM } else { 0 };
    let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u32;
    let (mode, cutoff) = match m.alpha_mode {
        AlphaMode::Opaque => (0, 0.0),
        AlphaMode::Mask(c) => (1, c),
        AlphaMode::Blend => (2, 0.0),
    };
    uv1 | mode << 5 | byte(cutoff) << 7 | byte(m.alpha) << 15 | transform
}

/// What the device cannot take, refused before anything is allocated: an image larger than
/// its `maxImageDimension2D` (loaders cap images at their own limit, which a device may be
/// below), and an index past its mesh's vertices (the GPU would read out of bounds). The
/// message names the image or mesh, whose name names the file it came from.
pub fn check_against_device(scene: &Scene, max_image_dimension: u32) -> VkResult<()> {
    for img in &scene.images {
        if img.width > max_image_dimension || img.height > max_image_dimension {
            return Err(VkError::Unsupported(format!(
                "{}: {}x{} pixels is above this GPU's maxImageDimension2D, {max_image_dimension}",
                img.name, img.width, img.height
            )));
        }
    }
    for m in &scene.meshes {
        if let Some(bad) = m.indices.iter().find(|i| **i as usize >= m.vertices.len()) {
            return Err(VkError::Unsupported(format!(
                "scene '{}', mesh '{}': index {bad} is not below its vertex count {}",
                scene.name,
                m.name,
                m.vertices.len()
            )));
        }
    }
    Ok(())
}

impl SceneGpu {
    /// Uploads `scene`; with `batching`, its static draws are also merged into batches
    /// (static_batches.rs), whose pre-placed vertices follow the meshes' in the buffers.
    pub fn upload(gpu: &Arc<Gpu>, scene: &Scene, batching: bool) -> VkResult<SceneGpu> {
        check_against_device(scene, gpu.limits.max_image_dimension2_d)?;
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut skin_vertices: Vec<crate::anim::SkinVertex> = Vec::new();
        let mut ranges = Vec::new();
        // Per mesh: its byte offset in the skin buffer, if skinned.
        let mut skin_offsets = Vec::new();
        // Per mesh: the index (in vec4 pairs) of its first displacement.
        let mut deltas: Vec<[f32; 4]> = Vec::new();
        let mut delta_base = Vec::new();
        for m in &scene.meshes {
            delta_base.push((deltas.len() / 2) as u32);
            for t in m.morph_targets.iter().take(MAX_MORPH_TARGETS) {
                for (p, n) in t.positions.iter().zip(&t.normals) {
                    deltas.push([p[0], p[1], p[2], 0.0]);
                    deltas.push([n[0], n[1], n[2], 0.0]);
                }
            }
            ranges.push((indices.len() as u32, m.indices.len() as u32, vertices.len() as i32));
            let skinned = m.skin.len() == m.vertices.len() && !m.skin.is_empty();
            skin_offsets.push(skinned.then(|| std::mem::size_of_val(skin_vertices.as_slice()) as u64));
            if skinned {
                skin_vertices.extend_from_slice(&m.skin);
            }
            vertices.extend_from_slice(&m.vertices);
            indices.extend_from_slice(&m.indices);
        }
        // Textures: every scene image, plus white defaults so untextured materials sample 1.0.
        let mut textures = Vec::new();
        for (i, img) in scene.images.iter().enumerate() {
            let format = if img.srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM };
            textures.push(Image::texture(
                gpu,
                format,
                img.width,
                img.height,
                &img.rgba8,
                &format!("{} image {i} ({})", scene.name, img.name),
            )?);
        }
        let white_srgb = textures.len();
        textures.push(Image::texture(gpu, vk::Format::R8G8B8A8_SRGB, 1, 1, &[255; 4], "white (sRGB)")?);
        let white_linear = textures.len();
        textures.push(Image::texture(gpu, vk::Format::R8G8B8A8_UNORM, 1, 1, &[255; 4], "white (linear)")?);
        // (0.5, 0.5, 1) after decoding: the tangent-space normal that changes nothing.
        let flat_normal = textures.len();
        textures.push(Image::texture(gpu, vk::Format::R8G8B8A8_UNORM, 1, 1, &[128, 128, 255, 255], "flat normal")?);

        let mut sampler_index: HashMap<SamplerDesc, usize> = HashMap::new();
        let mut samplers: Vec<Sampler> = Vec::new();
        let mut sampler_for = |d: SamplerDesc| -> VkResult<vk::Sampler> {
            if let Some(i) = sampler_index.get(&d) {
                return Ok(samplers[*i].raw);
            }
            samplers.push(Sampler::new(gpu, &sampler_info(&d), &format!("material sampler {}", samplers.len()))?);
            sampler_index.insert(d, samplers.len() - 1);
            Ok(samplers[samplers.len() - 1].raw)
        };

        // One set per distinct combination of textures (images, samplers, UV sets, transforms).
        let material_layout = DescriptorSetLayout::new(gpu, MATERIAL_BINDINGS, "set 2 (per material)")?;
        let mut keys: Vec<[Option<TextureRef>; 5]> = Vec::new();
        for d in &scene.draws {
            let k = d.material.textures();
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        // Each set's UV transforms, at offsets the device allows for a uniform buffer range.
        let block = std::mem::size_of::<MaterialUvTransforms>() as u64;
        let align = gpu.limits.min_uniform_buffer_offset_alignment.max(1);
        let stride = block.div_ceil(align) * align;
        let mut uv_bytes = vec![0u8; stride as usize * keys.len()];
        for (k, key) in keys.iter().enumerate() {
            let at = k * stride as usize;
            uv_bytes[at..at + block as usize].copy_from_slice(MaterialUvTransforms::of(key).as_bytes());
        }
        let uv_transforms = if keys.is_empty() {
            None
        } else {
            Some(Buffer::with_data(
                gpu,
                BufferDesc::gpu_only(0, vk::BufferUsageFlags::UNIFORM_BUFFER).category("materials"),
                &uv_bytes,
                &format!("{} material UV transforms", scene.name),
            )?)
        };
        let (material_pool, sets) = match &uv_transforms {
            None => (None, Vec::new()),
            Some(uv_buffer) => {
                let (pool, sets) = DescriptorPool::for_sets(gpu, &material_layout, keys.len() as u32, "materials")?;
                for (k, (key, set)) in keys.iter().zip(&sets).enumerate() {
                    let mut bind = |t: Option<TextureRef>, white: usize| -> VkResult<Descriptor> {
                        let (image, sampler) = match t {
                            Some(t) if t.image < white_srgb => (t.image, t.sampler),
                            _ => (white, SamplerDesc::default()),
                        };
                        Ok(Descriptor::SampledImage(textures[image].view, sampler_for(sampler)?))
                    };
                    let writes = [
                        (0, bind(key[0], white_srgb)?),
                        (1, bind(key[1], white_linear)?),
                        (2, bind(key[2], white_srgb)?),
                        (3, bind(key[3], flat_normal)?),
                        (4, bind(key[4], white_linear)?),
                        (5, Descriptor::UniformBufferRange(uv_buffer.raw, k as u64 * stride, block)),
                    ];
                    write_set(gpu, &material_layout, *set, &writes);
                }
                (Some(pool), sets)
            }
        };

        let mesh_bounds: Vec<Option<(glam::Vec3, glam::Vec3)>> = scene.meshes.iter().map(|m| m.bounds()).collect();
        let mut triangle_count = 0;
        let joint_bases = crate::anim::joint_bases(scene);
        let mut morph_draws = Vec::new();
        let mut morph_weight_count = 0;
        let draws: Vec<GpuDraw> = scene
            .draws
            .iter()
            .enumerate()
            .filter_map(|(scene_draw, d)| {
                let (first_index, index_count, vertex_offset) = *ranges.get(d.mesh)?;
                // Skinned: the mesh has joints and the draw a skin of its rig.
                let skin = d.anim.and_then(|a| Some((a.rig, a.skin?)));
                let skinned = match (skin, skin_offsets[d.mesh]) {
                    (Some((rig, s)), Some(offset)) => Some((joint_bases[rig][s], offset)),
                    _ => None,
                };
                let mesh = &scene.meshes[d.mesh];
                let targets = mesh.morph_targets.len().min(MAX_MORPH_TARGETS);
                let morph = if targets > 0 {
                    let first_weight = morph_weight_count;
                    morph_weight_count += targets;
                    morph_draws.push((
                        scene_draw,
                        first_weight,
                        d.morph_weights[..targets.min(d.morph_weights.len())].to_vec(),
                    ));
                    // Skinned draws bind their vertices at an offset: gl_VertexIndex is local.
                    let base = if skinned.is_some() { 0 } else { vertex_offset as u32 };
                    [
                        delta_base[d.mesh].wrapping_sub(base),
                        mesh.vertices.len() as u32,
                        (first_weight as u32) << 8 | targets as u32,
                    ]
                } else {
                    [0; 3]
                };
                triangle_count += index_count as u64 / 3;
                // Once per mesh, not per draw: one mesh may be drawn many times.
                let local_bounds = if skinned.is_some() || morph[2] & 0xff != 0 { None } else { mesh_bounds[d.mesh] };
                let m = &d.material;
                let key = m.textures();
                let material_set = sets[keys.iter().position(|k| *k == key)?];
                Some(GpuDraw {
                    first_index,
                    index_count,
                    vertex_offset,
                    push: DrawPush {
                        model: d.transform.to_cols_array(),
                        // w: occlusion strength (the map is applied in the shader).
                        base_color: [m.base_color.x, m.base_color.y, m.base_color.z, m.occlusion],
                        material: [m.metallic, m.roughness, if m.unlit { 1.0 } else { 0.0 }, m.normal_scale],
                        emissive: [m.emissive.x, m.emissive.y, m.emissive.z, draw_flags(m) as f32],
                        skin: [skinned.map(|s| s.0).unwrap_or(0), morph[0], morph[1], morph[2]],
                    },
                    material_set,
                    double_sided: m.double_sided,
                    scene_draw,
                    skinned: skinned.map(|(_, skin_offset)| {
                        (vertex_offset as u64 * std::mem::size_of::<Vertex>() as u64, skin_offset)
                    }),
                    local_bounds,
                })
            })
            .collect();
        let batches = if batching {
            let base = (vertices.len(), indices.len(), skin_vertices.len());
            let (batches, geometry) = super::static_batches::StaticBatches::build(scene, &draws, base);
            vertices.extend_from_slice(&geometry.vertices);
            indices.extend_from_slice(&geometry.indices);
            skin_vertices.extend_from_slice(&geometry.skin);
            batches
        } else {
            Default::default()
        };
        // SAFETY (both casts): Vertex is repr(C) f32 data; u32 has no invalid bit patterns.
        let vbytes = unsafe {
            std::slice::from_raw_parts(vertices.as_ptr().cast::<u8>(), std::mem::size_of_val(vertices.as_slice()))
        };
        let ibytes = unsafe {
            std::slice::from_raw_parts(indices.as_ptr().cast::<u8>(), std::mem::size_of_val(indices.as_slice()))
        };
        let vertices = Buffer::with_data(
            gpu,
            BufferDesc::gpu_only(0, vk::BufferUsageFlags::VERTEX_BUFFER).category("geometry"),
            vbytes,
            &format!("{} vertices", scene.name),
        )?;
        let indices = Buffer::with_data(
            gpu,
            BufferDesc::gpu_only(0, vk::BufferUsageFlags::INDEX_BUFFER).category("geometry"),
            ibytes,
            &format!("{} indices", scene.name),
        )?;
        let skin_vertices = if skin_vertices.is_empty() {
            None
        } else {
            // SAFETY: SkinVertex is repr(C) u16/f32 data without padding (8 + 16 bytes).
            let bytes = unsafe {
                std::slice::from_raw_parts(
                    skin_vertices.as_ptr().cast::<u8>(),
                    std::mem::size_of_val(skin_vertices.as_slice()),
                )
            };
            Some(Buffer::with_data(
                gpu,
                BufferDesc::gpu_only(0, vk::BufferUsageFlags::VERTEX_BUFFER).category("geometry"),
                bytes,
                &format!("{} skin weights", scene.name),
            )?)
        };
        // morph_draws named scene draws; make them GPU draw indices.
        let morph_draws = morph_draws
            .into_iter()
            .filter_map(|(sd, w, defaults)| Some((draws.iter().position(|g| g.scene_draw == sd)?, w, defaults)))
            .collect();
        let morph_deltas = if deltas.is_empty() {
            None
        } else {
            // SAFETY: [f32; 4] has no padding.
            let bytes = unsafe {
                std::slice::from_raw_parts(deltas.as_ptr().cast::<u8>(), std::mem::size_of_val(deltas.as_slice()))
            };
            Some(Buffer::with_data(
                gpu,
                BufferDesc::gpu_only(0, vk::BufferUsageFlags::STORAGE_BUFFER).category("geometry"),
                bytes,
                &format!("{} morph targets", scene.name),
            )?)
        };
        Ok(SceneGpu {
            vertices,
            indices,
            skin_vertices,
            morph_deltas,
            morph_draws,
            morph_weight_count,
            draws,
            batches,
            triangle_count,
            _textures: textures,
            _samplers: samplers,
            _material_layout: material_layout,
            _material_pool: material_pool,
            _uv_transforms: uv_transforms,
        })
    }
}
