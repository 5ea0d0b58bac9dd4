//! The game inside the window: the level, the world on its fixed tick, the presenter, pause,
//! restart after the outcome, and recording the player's input as a replay.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use glam::Vec2;

use crate::game::input::{FixedStep, InputFrame, Replay, TICK};
use crate::game::level::Level;
use crate::game::present::{status_line, Presenter};
use crate::game::world::World;
use crate::render::frame_data::Camera;
use crate::render::Renderer;

/// Seconds the outcome banner stays before the game starts over.
const RESTART_AFTER: f32 = 5.0;

pub struct GameSession {
    pub level: Level,
    pub world: World,
    presenter: Presenter,
    step: FixedStep,
    pub paused: bool,
    seed: u64,
    /// Where to write the recording, and the recording.
    record: Option<(PathBuf, Replay)>,
    /// A replay being played back instead of the player's input.
    playback: Option<Replay>,
    over_for: f32,
}

impl GameSession {
    pub fn new(scene: &Path, seed: u64, record: Option<PathBuf>, playback: Option<Replay>) -> Result<GameSession> {
        let level = Level::load(scene).with_context(|| format!("loading the level {}", scene.display()))?;
        let seed = playback.as_ref().map_or(seed, |r| r.seed);
        let world = World::new(&level.scene, level.durations.clone(), seed)?;
        let presenter = Presenter::new(&level);
        Ok(GameSession {
            level,
            world,
            presenter,
            step: FixedStep::default(),
            paused: false,
            seed,
            record: record.map(|p| (p, Replay { seed, ..Default::default() })),
            playback,
            over_for: 0.0,
        })
    }

    /// Runs the ticks `elapsed` seconds of wall time call for with `input` (the mouse's turn
    /// spread over them), then poses the scene for the renderer.
    pub fn frame(&mut self, elapsed: f64, input: InputFrame, mouse_look: Vec2, renderer: Option<&mut Renderer>) {
        let ticks = if self.paused { 0 } else { self.step.advance(elapsed) };
        for _ in 0..ticks {
            let mut i = input;
            i.look += mouse_look / ticks as f32;
            let i = match &self.playback {
                Some(r) => r.input_at(self.world.tick),
                None => i.sanitized(),
            };
            if let Some((_, rec)) = &mut self.record {
                rec.record(self.world.tick, i);
            }
            self.world.step(i);
        }
        if self.world.over() && !self.paused {
            self.over_for += elapsed as f32;
            if self.over_for > RESTART_AFTER && self.playback.is_none() {
                self.restart();
            }
        }
        if let Some(r) = renderer {
            let dt = if self.paused { 0.0 } else { ticks as f32 * TICK };
            self.presenter.apply(&self.level, &self.world, r, dt);
        }
        self.world.events.clear();
    }

    fn restart(&mut self) {
        self.save_recording();
        if let Ok(w) = World::new(&self.level.scene, self.level.durations.clone(), self.seed.wrapping_add(1)) {
            self.seed = self.seed.wrapping_add(1);
            self.world = w;
            self.presenter = Presenter::new(&self.level);
            self.over_for = 0.0;
            if let Some((_, rec)) = &mut self.record {
                *rec = Replay { seed: self.seed, ..Default::default() };
            }
        }
    }

    pub fn camera(&self) -> Camera {
        self.presenter.camera(&self.world)
    }

    pub fn status(&self) -> String {
        let mut s = status_line(&self.world);
        if self.paused {
            s.push_str("  |  PAUSED (Esc: resume, Q: quit)");
        }
        s
    }

    /// Writes the recording so far (on quit, and before a restart).
    pub fn save_recording(&self) {
        if let Some((path, rec)) = &self.record {
            let mut rec = rec.clone();
            rec.end = rec.end.max(self.world.tick);
            match std::fs::write(path, rec.to_text()) {
                Ok(()) => eprintln!("recorded {} ticks into {}", self.world.tick, path.display()),
                Err(e) => eprintln!("error: cannot write the recording {}: {e}", path.display()),
            }
        }
    }
}
