//! YAMIDAMA: a dark-fantasy action game and the explicit Vulkan renderer that draws it.
//!
//! Layers, bottom up: `vk` (thin Vulkan layer on raw `ash`), `render` (passes and the frame
//! graph), `scene` (what is drawn), `app` (headless rendering and the window).

pub mod app;
pub mod assets;
pub mod audio;
pub mod bounded_read;
pub mod content;
pub mod fuzz_targets;
pub mod game;
pub mod render;
pub mod scene;
pub mod script;
pub mod settings;
pub mod shaders;
pub mod ui;
pub mod vk;
