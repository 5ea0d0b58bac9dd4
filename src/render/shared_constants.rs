//! Constants shared by Rust and GLSL, written once here. build.rs turns every
//! `pub const NAME: u32 = VALUE;` line of this file into `#define NAME VALUEu` in the generated
//! header `shared_constants.glsl`, which shaders include.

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
