//! `yamidama check-scripts`: the enemy state scripts checked without running the game.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::script_sources;

// `yamidama check-scripts`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct CheckOpts {
    /// A script root (holding ai/<kind>/<state>.lua) or a mod (with a mod.toml). Default: the
    /// shipped scripts/.
    pub dir: Option<PathBuf>,
    /// As on play and replay: mods (folders with a mod.toml) stacked over the shipped scripts
    /// in the order given, or one script root first. Repeatable.
    #[arg(long)]
    pub scripts: Vec<PathBuf>,
    /// Print the LuaLS type stubs for the API (scripts/api/yamidama.lua) and exit.
    #[arg(long)]
    pub stubs: bool,
    /// Print the API reference table (docs/modding.md) and exit.
    #[arg(long)]
    pub reference: bool,
}

/// `yamidama check-scripts`: loads the stack of scripts and prints its load order and every
/// problem; an error when there is one.
pub fn run(opts: &CheckOpts) -> Result<()> {
    if opts.stubs {
        print!("{}", crate::script::api::stubs());
        return Ok(());
    }
    if opts.reference {
        print!("{}", crate::script::api::reference_table());
        return Ok(());
    }
    let folders: Vec<PathBuf> = opts.dir.iter().chain(&opts.scripts).cloned().collect();
    let sources = script_sources(&folders)?;
    let problems = crate::script::check::check_stack(&sources);
    if let Ok(rt) = crate::script::Runtime::load_stack(&sources) {
        for line in &rt.report {
            println!("{line}");
        }
    }
    for p in &problems {
        println!("{p}");
    }
    let what = std::iter::once(sources.root.display().to_string())
        .chain(sources.mods.iter().map(|m| m.display().to_string()))
        .collect::<Vec<_>>()
        .join(" + ");
    if problems.is_empty() {
        println!("scripts under {what} are fine");
        Ok(())
    } else {
        anyhow::bail!("{} problem(s) in the scripts under {what}", problems.len())
    }
}
