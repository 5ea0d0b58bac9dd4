//! YAMIDAMA: a dark-fantasy action game and the explicit Vulkan renderer that draws it.
//!
//! Layers, bottom up: `vk` (thin Vulkan layer on raw `ash`), `anim` (clips, poses, rigs),
//! `scene` (what is drawn), `assets` (files into scenes: glTF, scene files), `render` (the
//! frame graph and its passes), `frame_input` (what the game hands the renderer each frame),
//! `game` and `script` (the simulation, which never touches the renderer), `app` (headless
//! rendering, the window, the CLI's subcommands).

pub mod anim;
pub mod app;
pub mod assets;
pub mod audio;
pub mod bounded_read;
pub mod content;
pub mod frame_input;
pub mod fuzz_targets;
pub mod game;
pub mod profiling;
pub mod render;
pub mod scene;
pub mod script;
pub mod settings;
pub mod shader_compile;
pub mod shaders;
pub mod ui;
pub mod vk;
