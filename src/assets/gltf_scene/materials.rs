//! glTF materials as the renderer's: metallic-roughness factors, the five textures with their
//! samplers, UV sets and KHR_texture_transform, emissive strength, unlit, alpha modes. Each
//! image source becomes one image per colour space it is used in, within the image budget.

use glam::Vec3;

use super::Builder;
use crate::assets::gltf_texture_ext::Slot;
use crate::assets::{gltf_io, AssetError};
use crate::scene::{AlphaMode, ImageData, Material, SamplerDesc, TextureRef, UvTransform, Wrap};

impl Builder<'_> {
    pub(super) fn material(&mut self, m: &gltf::Material<'_>) -> Result<Material, AssetError> {
        let pbr = m.pbr_metallic_roughness();
        let c = pbr.base_color_factor();
        let clamp01 = |x: f32| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
        // (texture, its UV set), sRGB, slot; read in this order, which is the order their
        // images join the scene.
        let slots = [
            (m.occlusion_texture().map(|t| (t.texture(), t.tex_coord())), false, Slot::Occlusion),
            (pbr.base_color_texture().map(|t| (t.texture(), t.tex_coord())), true, Slot::BaseColor),
            (pbr.metallic_roughness_texture().map(|t| (t.texture(), t.tex_coord())), false, Slot::MetallicRoughness),
            (m.emissive_texture().map(|t| (t.texture(), t.tex_coord())), true, Slot::Emissive),
            (m.normal_texture().map(|t| (t.texture(), t.tex_coord())), false, Slot::Normal),
        ];
        let mut textures = [None; 5];
        for (out, (texture, srgb, slot)) in textures.iter_mut().zip(slots) {
            if let Some((t, tex_coord)) = texture {
                *out = self.texture(&t, tex_coord, srgb, (m.index(), slot))?;
            }
        }
        let [occlusion_texture, base_color_texture, metallic_roughness_texture, emissive_texture, normal_texture] =
            textures;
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
