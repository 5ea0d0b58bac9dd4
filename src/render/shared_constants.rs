//! Constants shared by Rust and GLSL, written once here. build.rs turns every
//! `pub const NAME: u32 = VALUE;` line of this file into `#define NAME VALUEu` (and every
//! `pub const NAME: f32 = VALUE;` into `#define NAME VALUE`) in the generated header
//! `shared_constants.glsl`, which shaders include.

/// Debug views (`FrameUniforms.viewport.z`), chosen with `--view`.
pub const VIEW_LIT: u32 = 0;
pub const VIEW_ALBEDO: u32 = 1;
pub const VIEW_NORMAL: u32 = 2;
pub const VIEW_DEPTH: u32 = 3;
pub const VIEW_ROUGHNESS: u32 = 4;
pub const VIEW_METALLIC: u32 = 5;
pub const VIEW_EMISSION: u32 = 6;

/// Bits of `FrameUniforms.viewport.w`.
pub const FRAME_FLAG_SKY_PASS: u32 = 1;

/// Workgroup edge of the full-screen compute passes (lighting, sky).
pub const SCREEN_GROUP_SIZE: u32 = 8;

/// Debug view: lights per tile as a heat map over the lit image.
pub const VIEW_LIGHT_HEATMAP: u32 = 7;
/// Debug view: the lit result without post-processing (no exposure, no tonemap curve).
pub const VIEW_LIT_NO_POST: u32 = 8;
/// Debug view: world position (reconstructed from depth), as fract(position / 4 m).
pub const VIEW_POSITION: u32 = 9;

/// Light culling (`FrameUniforms.lights.y`): per-tile lists, or every light at every pixel.
pub const CULLING_TILED: u32 = 0;
pub const CULLING_NONE: u32 = 1;
/// Tiled, with the side-plane and depth tests only (no view-space box test).
pub const CULLING_PLANES: u32 = 2;

/// Edge of a light-culling tile in pixels: the lighting pass's workgroup is one tile.
pub const TILE_SIZE: u32 = 16;
/// Lights a tile's list holds; more are dropped and counted as an overflow.
pub const MAX_LIGHTS_PER_TILE: u32 = 512;
/// Lights per row of the `light.data` image (three RGBA32F texels each: light_data.glsl).
pub const LIGHTS_PER_ROW: u32 = 1024;

/// Words of the light-statistics buffer (set 0 binding 5), then LIGHT_STATS_BINS histogram
/// bins of lights per tile (bin 0: 0 lights, bin k: 2^(k-1) to 2^k - 1).
pub const LIGHT_STAT_OVERFLOW_TILES: u32 = 0;
pub const LIGHT_STAT_EVALS_LOW: u32 = 1;
pub const LIGHT_STAT_EVALS_HIGH: u32 = 2;
pub const LIGHT_STAT_MAX_PER_TILE: u32 = 3;
pub const LIGHT_STAT_SUM_PER_TILE: u32 = 4;
pub const LIGHT_STAT_TILES: u32 = 5;
pub const LIGHT_STAT_HISTOGRAM: u32 = 8;
pub const LIGHT_STATS_BINS: u32 = 14;

/// Tonemapping curves (`FrameUniforms.params.w`), chosen with `--set tonemap`.
pub const TONEMAP_ACES: u32 = 0;
pub const TONEMAP_NEUTRAL: u32 = 1;

/// Bit of `FrameUniforms.viewport.w`: the sun's shadow map exists (the `shadows` effect).
pub const FRAME_FLAG_SHADOWS: u32 = 2;

/// Shadow filtering (`FrameUniforms.shadow_mode.x`), chosen with `--set shadow_filter`.
pub const SHADOW_FILTER_VSM: u32 = 0;
pub const SHADOW_FILTER_HARD: u32 = 1;
pub const SHADOW_FILTER_PCF2: u32 = 2;
pub const SHADOW_FILTER_PCF5: u32 = 3;

/// Debug view: the sun's visibility (1 lit, 0 in shadow) as grey.
pub const VIEW_SHADOW: u32 = 10;
/// Debug view: the shadow map stretched over the screen (VSM: mean depth red, standard
/// deviation green; otherwise depth).
pub const VIEW_SHADOW_MAP: u32 = 11;

/// Bit of `FrameUniforms.viewport.w`: bloom's chains exist (the `bloom` effect).
pub const FRAME_FLAG_BLOOM: u32 = 4;

/// Steps of the bloom pass (its push constant).
pub const BLOOM_STEP_PREFILTER: u32 = 0;
pub const BLOOM_STEP_DOWN: u32 = 1;
pub const BLOOM_STEP_UP: u32 = 2;

/// Steps of the compute post pass (its push constant): HDR to display values, FXAA, upscale.
pub const POST_STEP_TONEMAP: u32 = 0;
pub const POST_STEP_FXAA: u32 = 1;
pub const POST_STEP_UPSCALE: u32 = 2;

/// Debug view: bloom's contribution alone (what is added to the image before tonemapping).
pub const VIEW_BLOOM: u32 = 12;

/// Image-based lighting (`FrameUniforms.env.x`): none (the hemispherical ambient), the
/// prefiltered chain with the BRDF table, or plain sky mips by roughness (`--set ibl`).
pub const IBL_NONE: u32 = 0;
pub const IBL_PREFILTERED: u32 = 1;
pub const IBL_MIP: u32 = 2;

/// The largest radiance an HDR target is given (shaders_glsl/include/radiance.glsl): under
/// half float's largest finite value, 65504, so that a stored sum never rounds to infinity.
pub const HDR_MAX: f32 = 65000.0;

/// Textures of a material, in set 2's binding order (base colour, metallic-roughness,
/// emissive, normal, occlusion): `Material::textures`.
pub const MATERIAL_TEXTURES: u32 = 5;
/// Bit of the G-buffer draw's packed flags (`DrawPush::emissive.w`): one of the material's
/// textures has a KHR_texture_transform, so the shader reads the material's UV transforms
/// (set 2 binding 5). Bit 23, the last one a float holds exactly with the bits below it.
pub const DRAW_FLAG_UV_TRANSFORM: u32 = 8388608;
