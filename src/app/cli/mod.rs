//! The subcommands of the `yamidama` binary: each one's options (their doc comments are its
//! `--help`), checks and what it prints, over the library's headless renderer, window, bench,
//! replays and content. `src/main.rs` parses the command line and calls `run` here.

pub mod bake;
pub mod bench;
pub mod check_scripts;
pub mod play;
pub mod render;
pub mod replay;
pub mod soak;

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

// --scene, --gpu, --set and --view: play's and render's.
#[derive(Args, Clone)]
pub struct SceneOpts {
    /// Scene to load (built-in: demo). Default: demo.
    #[arg(long)]
    pub scene: Option<String>,
    /// GPU to use: an index from `yamidama gpus`, or part of its name. Default: the best one.
    #[arg(long)]
    pub gpu: Option<String>,
    /// Set a knob, KEY=VALUE (repeatable); `yamidama render --help` lists the keys.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// What to show: lit, albedo, normal, depth, roughness, metallic, emission, lights (per-tile
    /// heat map), lit_no_post, position.
    #[arg(long, default_value = "lit")]
    pub view: String,
}

/// The `--scripts` folders as what the game runs: mods stacked over the shipped scripts.
pub fn script_sources(folders: &[PathBuf]) -> Result<crate::script::Sources> {
    crate::script::Sources::from_folders(folders, &crate::script::default_root()).map_err(anyhow::Error::msg)
}
