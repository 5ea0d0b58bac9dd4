//! `yamidama replay FILE`: plays a recorded game back and prints its outcome line.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};

use crate::game::input::Replay;
use crate::game::level::{default_scene, Level};
use crate::game::replay::{self, Autopilot, Outcome};
use crate::game::world::World;

#[derive(Clone, Debug)]
pub struct ReplayArgs {
    pub file: PathBuf,
    pub scene: Option<PathBuf>,
    /// Record the autopilot's game into `file` first (at most this many seconds), then play it.
    pub record_autopilot: Option<(u64, f32)>,
}

pub fn load_level(scene: Option<&Path>) -> Result<Level> {
    let path = scene.map(Path::to_path_buf).unwrap_or_else(default_scene);
    Level::load(&path).with_context(|| format!("loading the level {}", path.display()))
}

/// Runs the replay without a window: the simulation only.
pub fn run_headless(args: &ReplayArgs) -> Result<Outcome> {
    let level = load_level(args.scene.as_deref())?;
    if let Some((seed, seconds)) = args.record_autopilot {
        let mut w = World::new(&level.scene, level.durations.clone(), seed)?;
        let mut pilot = Autopilot::new(true, true);
        let (rec, out) = replay::record(&mut w, &mut pilot, seed, (seconds * 60.0) as u64);
        std::fs::write(&args.file, rec.to_text()).with_context(|| format!("writing {}", args.file.display()))?;
        eprintln!("recorded the autopilot into {} ({out})", args.file.display());
    }
    let name = args.file.display().to_string();
    let text = std::fs::read_to_string(&args.file).with_context(|| format!("reading {name}"))?;
    let rec = Replay::parse(&text, &name)?;
    let mut w = World::new(&level.scene, level.durations.clone(), rec.seed)?;
    let started = std::time::Instant::now();
    let mut last_report = 0;
    let out = replay::play(&mut w, &rec, |w| {
        let s = w.tick / 600;
        if s > last_report {
            last_report = s;
            eprintln!(
                "  {:>4.0} s  hp {:>3.0}  phase {:?}  enemies left {}",
                w.seconds(),
                w.hero.hp,
                w.phase,
                w.enemies.iter().filter(|e| e.alive()).count()
            );
        }
    });
    eprintln!(
        "simulated {} ticks in {:.2} s ({:.0} ticks/s)",
        w.tick,
        started.elapsed().as_secs_f64(),
        w.tick as f64 / started.elapsed().as_secs_f64().max(1e-9)
    );
    Ok(out)
}
