//! Input in the window: the keyboard and mouse (the fly camera's, and the mouse as the game's
//! camera stick), gamepads, and the debug keys.

use std::collections::HashSet;

use glam::{Vec2, Vec3};
use winit::keyboard::KeyCode;

use crate::app::game_session::GameSession;
use crate::render::frame_data::{Camera, View};
use crate::render::Renderer;
use crate::settings::Culling;

/// Radians the camera turns per pixel of mouse movement.
const MOUSE_TURN: f32 = 0.003;

#[derive(Default)]
pub(super) struct Input {
    pub keys: HashSet<KeyCode>,
    /// A mouse button is held (the fly camera looks around).
    pub looking: bool,
    /// Mouse movement since the last frame, in pixels.
    pub mouse_delta: (f64, f64),
}

impl Input {
    /// Moves and turns the fly camera by the keys held and the mouse, over `dt` seconds.
    pub fn fly(&mut self, camera: &mut Camera, dt: f32) {
        if self.looking {
            camera.yaw -= self.mouse_delta.0 as f32 * MOUSE_TURN;
            camera.pitch = (camera.pitch - self.mouse_delta.1 as f32 * MOUSE_TURN).clamp(-1.5, 1.5);
        }
        self.mouse_delta = (0.0, 0.0);
        let held = |c| self.keys.contains(&c);
        let speed = if held(KeyCode::ShiftLeft) { 12.0 } else { 4.0 } * dt;
        let (f, r) = (camera.forward(), camera.right());
        let mut m = Vec3::ZERO;
        if held(KeyCode::KeyW) {
            m += f;
        }
        if held(KeyCode::KeyS) {
            m -= f;
        }
        if held(KeyCode::KeyD) {
            m += r;
        }
        if held(KeyCode::KeyA) {
            m -= r;
        }
        if held(KeyCode::KeyE) || held(KeyCode::Space) {
            m += Vec3::Y;
        }
        if held(KeyCode::KeyQ) || held(KeyCode::ControlLeft) {
            m -= Vec3::Y;
        }
        camera.position += m.normalize_or_zero() * speed;
    }

    /// The mouse's movement since the last frame, taken, in stick units of the game camera's
    /// turn rate.
    pub fn game_look(&mut self) -> Vec2 {
        let d = std::mem::take(&mut self.mouse_delta);
        let per_pixel = MOUSE_TURN / crate::game::camera::LOOK_RATE;
        Vec2::new(d.0 as f32 * per_pixel, -(d.1 as f32) * per_pixel)
    }
}

/// Gamepad buttons become key names (`PadSouth`...) for the game; the first connected pad's
/// sticks drive moving and the camera.
pub(super) fn poll_pads(pads: &mut gilrs::Gilrs, game: &mut GameSession) {
    while let Some(ev) = pads.next_event() {
        let (button, down) = match ev.event {
            gilrs::EventType::ButtonPressed(b, _) => (b, true),
            gilrs::EventType::ButtonReleased(b, _) => (b, false),
            _ => continue,
        };
        game.key(&format!("Pad{button:?}"), down);
    }
    if let Some((_, pad)) = pads.gamepads().next() {
        use gilrs::Axis;
        let v = |a| pad.value(a);
        let left = Vec2::new(v(Axis::LeftStickX), v(Axis::LeftStickY));
        let right = Vec2::new(v(Axis::RightStickX), v(Axis::RightStickY));
        game.pad_sticks(left, right);
    }
}

/// The debug keys: V cycles the debug views; C switches light culling (tiled, brute force),
/// which the lighting pipelines are specialised on: true when the renderer must be rebuilt
/// with `r.settings`. F1 and F2, the profiler and the knob panel, are the dev overlay's
/// (`app/dev_overlay/`), which takes them before the game or the fly camera sees them.
pub(super) fn debug_key(code: KeyCode, r: &mut Renderer) -> bool {
    match code {
        KeyCode::KeyV => {
            let i = View::ALL.iter().position(|v| *v == r.view).unwrap_or(0);
            r.view = View::ALL[(i + 1) % View::ALL.len()];
        }
        KeyCode::F9 => crate::app::capture::request_next_frame(), // RenderDoc: app/capture.rs
        KeyCode::KeyC => {
            r.settings.culling = if r.settings.culling == Culling::Tiled { Culling::None } else { Culling::Tiled };
            return true;
        }
        _ => {}
    }
    false
}
