//! The game: a deterministic simulation on a fixed 60 Hz tick (`world/`) fed by device-
//! independent input (`input.rs`), with physics (`physics.rs`), the hero, the enemies, the
//! camera, and what presents it (`present.rs`: figures' poses, gates, the HUD's numbers).
//! Nothing here touches Vulkan: the renderer is driven through its public calls.

pub mod attacks;
pub mod camera;
pub mod combat;
pub mod config;
pub mod crowd;
pub mod debug_view;
pub mod enemy;
pub mod hash;
pub mod hero;
pub mod hud;
pub mod input;
pub mod level;
pub mod menu;
pub mod names;
pub mod nav;
pub mod physics;
pub mod present;
pub mod replay;
pub mod rng;
pub mod save;
pub mod surroundings;
pub mod tokens;
pub mod world;
