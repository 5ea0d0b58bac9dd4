//! The 2D overlay's content, without Vulkan: a texture atlas of glyphs (DejaVu Sans and
//! DejaVu Serif Bold, from the `dejavu` crate, rasterised with `ab_glyph`) and a few sprites
//! made by code, and a canvas that lays text, bars and sprites out as quads. The overlay
//! pass (`render/passes/overlay.rs`) draws the quads after post-processing.

pub mod atlas;
pub mod canvas;

pub use atlas::{Atlas, FontFace, Sprite};
pub use canvas::{Align, Canvas, Quad};
