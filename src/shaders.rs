//! SPIR-V compiled from `shaders_glsl/` by build.rs and embedded in the binary.

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The SPIR-V bytes of a shader, by its path under `shaders_glsl/`.
pub fn get(name: &str) -> Option<&'static [u8]> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// Every compiled shader's name.
pub fn names() -> impl Iterator<Item = &'static str> {
    SHADERS.iter().map(|(n, _)| *n)
}
