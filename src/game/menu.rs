//! The title screen, the pause menu and the settings menu: what they list, how the keys move
//! through them, and how they are drawn on the overlay. The session (app/game_session.rs)
//! acts on what they return.

use super::config::{Config, ACTIONS, DIFFICULTIES, PAD_ACTIONS, QUALITIES, RESOLUTIONS};
use crate::ui::canvas::srgb;
use crate::ui::{Align, Canvas, FontFace, Sprite};

/// Menu keys pressed this frame (from whatever the bindings and the gamepad say).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MenuInput {
    pub up: bool,
    pub down: bool,
    pub left: bool,
    pub right: bool,
    pub confirm: bool,
    pub back: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screen {
    Title,
    Paused,
    /// Settings, opened from the title or the pause menu.
    Settings {
        from_title: bool,
    },
    /// Waiting for a key to bind to action `ACTIONS[i]`.
    Rebind {
        action: usize,
        from_title: bool,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub enum MenuAction {
    Start,
    Resume,
    ToTitle,
    Quit,
    /// The settings changed (save them and apply what can be applied now).
    Changed,
}

#[derive(Clone, Debug)]
pub struct Menu {
    pub screen: Screen,
    pub selected: usize,
}

const TITLE_ITEMS: [&str; 3] = ["Start", "Settings", "Quit"];
const PAUSE_ITEMS: [&str; 3] = ["Resume", "Settings", "Back to title"];
/// Settings rows before the bindings: quality, resolution, fullscreen, vsync, three volumes,
/// difficulty.
const SETTING_ROWS: usize = 8;

fn step<T: PartialEq + Copy>(list: &[T], now: T, by: i32) -> T {
    let i = list.iter().position(|x| *x == now).unwrap_or(0) as i32;
    list[(i + by).rem_euclid(list.len() as i32) as usize]
}

impl Menu {
    pub fn new(screen: Screen) -> Menu {
        Menu { screen, selected: 0 }
    }

    /// The title's or the pause menu's row chosen: the first (`first`), Settings (it opens
    /// them, remembering which menu it came from), or the last (`last`).
    fn choose(&mut self, first: MenuAction, last: MenuAction, from_title: bool) -> Option<MenuAction> {
        match self.selected {
            0 => Some(first),
            1 => {
                self.screen = Screen::Settings { from_title };
                self.selected = 0;
                None
            }
            _ => Some(last),
        }
    }

    fn rows(&self) -> usize {
        match self.screen {
            Screen::Title => TITLE_ITEMS.len(),
            Screen::Paused => PAUSE_ITEMS.len(),
            Screen::Settings { .. } | Screen::Rebind { .. } => SETTING_ROWS + ACTIONS.len() + 1,
        }
    }

    /// Moves through the menu; `key` is the name of a key pressed this frame (for rebinding).
    pub fn update(&mut self, input: MenuInput, key: Option<&str>, config: &mut Config) -> Option<MenuAction> {
        if let Screen::Rebind { action, from_title } = self.screen {
            if let Some(k) = key {
                let name = ACTIONS[action].0;
                if k.starts_with("Pad") {
                    // A gamepad button rebinds the action's button (if it has one on a pad).
                    if PAD_ACTIONS.iter().any(|(a, _)| *a == name) {
                        config.pad_bindings.insert(name.to_string(), k.to_string());
                    }
                } else if k != "Escape" {
                    config.bindings.insert(name.to_string(), k.to_string());
                }
                self.screen = Screen::Settings { from_title };
                return (k != "Escape").then_some(MenuAction::Changed);
            }
            return None;
        }
        let n = self.rows();
        if input.up {
            self.selected = (self.selected + n - 1) % n;
        }
        if input.down {
            self.selected = (self.selected + 1) % n;
        }
        match self.screen {
            Screen::Title => {
                if input.confirm {
                    return self.choose(MenuAction::Start, MenuAction::Quit, true);
                }
                None
            }
            Screen::Paused => {
                if input.back {
                    return Some(MenuAction::Resume);
                }
                if input.confirm {
                    return self.choose(MenuAction::Resume, MenuAction::ToTitle, false);
                }
                None
            }
            Screen::Settings { from_title } => {
                let leave = |m: &mut Menu| {
                    m.screen = if from_title { Screen::Title } else { Screen::Paused };
                    m.selected = 1;
                };
                if input.back || (input.confirm && self.selected == n - 1) {
                    leave(self);
                    return None;
                }
                let by = i32::from(input.right) - i32::from(input.left);
                let r = self.selected;
                if r >= SETTING_ROWS && r < n - 1 {
                    if input.confirm {
                        self.screen = Screen::Rebind { action: r - SETTING_ROWS, from_title };
                    }
                    return None;
                }
                if by == 0 && !input.confirm {
                    return None;
                }
                let by = if by == 0 { 1 } else { by };
                let vol = |v: &mut f32| *v = ((*v * 10.0).round() + by as f32).clamp(0.0, 10.0) / 10.0;
                match r {
                    0 => config.quality = step(&QUALITIES, config.quality.as_str(), by).to_string(),
                    1 => {
                        let (w, h) = step(&RESOLUTIONS, (config.width, config.height), by);
                        config.width = w;
                        config.height = h;
                    }
                    2 => config.fullscreen = !config.fullscreen,
                    3 => config.vsync = !config.vsync,
                    4 => vol(&mut config.master_volume),
                    5 => vol(&mut config.music_volume),
                    6 => vol(&mut config.effects_volume),
                    // The next new game plays it (a difficulty is a script layer).
                    _ => config.difficulty = step(&DIFFICULTIES, config.difficulty.as_str(), by).to_string(),
                }
                Some(MenuAction::Changed)
            }
            Screen::Rebind { .. } => None,
        }
    }

    pub fn draw(&self, config: &Config, c: &mut Canvas<'_>, warning: Option<&str>) {
        let s = c.scale;
        let cx = c.width * 0.5;
        let gold = srgb(0.92, 0.78, 0.45, 1.0);
        let pale = srgb(0.85, 0.82, 0.76, 1.0);
        let dim = srgb(0.55, 0.52, 0.48, 1.0);
        let (items, title): (Vec<String>, &str) = match self.screen {
            Screen::Title => (TITLE_ITEMS.iter().map(|s| s.to_string()).collect(), "YAMIDAMA"),
            Screen::Paused => (PAUSE_ITEMS.iter().map(|s| s.to_string()).collect(), "Paused"),
            Screen::Settings { .. } | Screen::Rebind { .. } => {
                let pct = |v: f32| format!("{:.0}%", v * 100.0);
                let onoff = |b: bool| if b { "on" } else { "off" }.to_string();
                let mut rows = vec![
                    format!("Quality: {}", config.quality),
                    format!("Resolution: {}x{}", config.width, config.height),
                    format!("Fullscreen: {}", onoff(config.fullscreen)),
                    format!("Vsync: {}", onoff(config.vsync)),
                    format!("Master volume: {}", pct(config.master_volume)),
                    format!("Music volume: {}", pct(config.music_volume)),
                    format!("Effects volume: {}", pct(config.effects_volume)),
                    format!("Difficulty: {} (next game)", config.difficulty),
                ];
                for (i, (a, _)) in ACTIONS.iter().enumerate() {
                    let key = match self.screen {
                        Screen::Rebind { action, .. } if action == i => "press a key or button...".to_string(),
                        _ if config.pad_of(a).is_empty() => config.key_of(a).to_string(),
                        _ => format!("{} / {}", config.key_of(a), config.pad_of(a)),
                    };
                    rows.push(format!("{}: {key}", a.replace('_', " ")));
                }
                rows.push("Back".into());
                (rows, "Settings")
            }
        };
        c.fill([0.0, 0.0, 0.0, 0.45]);
        let big = if self.screen == Screen::Title { 96.0 } else { 56.0 } * s;
        let top = c.height * if self.screen == Screen::Title { 0.2 } else { 0.08 };
        c.sprite(Sprite::Band, 0.0, top - big * 0.3, c.width, big * 1.6, [0.0, 0.0, 0.0, 0.6]);
        c.shadowed(FontFace::SerifBold, big, cx, top, Align::Centre, srgb(0.8, 0.12, 0.08, 1.0), title);
        if self.screen == Screen::Title {
            c.shadowed(FontFace::Sans, 20.0 * s, cx, top + big * 1.1, Align::Centre, dim, "a dark-fantasy action game");
        }
        let long = items.len() > 5;
        let size = if long { 19.0 } else { 30.0 } * s;
        let gap = size * 1.45;
        let first = if long { top + big * 1.5 } else { c.height * 0.52 };
        let n = items.len();
        for (i, text) in items.iter().enumerate() {
            // Settings: the options and Back on the left, the key bindings on the right.
            let (x, row) = match long {
                false => (cx, i),
                true if i >= SETTING_ROWS && i < n - 1 => (c.width * 0.7, i - SETTING_ROWS),
                true if i == n - 1 => (c.width * 0.3, SETTING_ROWS + 1),
                true => (c.width * 0.3, i),
            };
            let y = first + row as f32 * gap;
            let chosen = i == self.selected;
            if chosen {
                let w = c.measure(FontFace::Sans, size, text) + 40.0 * s;
                c.rect(x - w * 0.5, y - size * 0.15, w, size * 1.35, [0.35, 0.04, 0.02, 0.6]);
            }
            c.shadowed(FontFace::Sans, size, x, y, Align::Centre, if chosen { gold } else { pale }, text);
        }
        let help = match self.screen {
            Screen::Settings { .. } => "up/down choose, left/right change, Enter rebinds a key or button, Esc back",
            Screen::Rebind { .. } => "press the new key (Esc keeps the old one)",
            _ => "up/down choose, Enter confirm",
        };
        c.shadowed(FontFace::Sans, 16.0 * s, cx, c.height - 34.0 * s, Align::Centre, dim, help);
        if let Some(w) = warning {
            c.shadowed(FontFace::Sans, 15.0 * s, 16.0 * s, 12.0 * s, Align::Left, srgb(0.95, 0.6, 0.3, 1.0), w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(f: impl Fn(&mut MenuInput)) -> MenuInput {
        let mut i = MenuInput::default();
        f(&mut i);
        i
    }

    #[test]
    fn title_settings_and_back_and_rebinding() {
        let mut c = Config::default();
        let mut m = Menu::new(Screen::Title);
        assert_eq!(m.update(press(|i| i.confirm = true), None, &mut c), Some(MenuAction::Start));
        m.update(press(|i| i.down = true), None, &mut c);
        m.update(press(|i| i.confirm = true), None, &mut c);
        assert_eq!(m.screen, Screen::Settings { from_title: true });
        // Quality up one step from high.
        assert_eq!(m.update(press(|i| i.right = true), None, &mut c), Some(MenuAction::Changed));
        assert_eq!(c.quality, "ultra");
        // Down to "attack" and rebind it to F.
        let attack = SETTING_ROWS + ACTIONS.iter().position(|(a, _)| *a == "attack").unwrap();
        for _ in 0..attack {
            m.update(press(|i| i.down = true), None, &mut c);
        }
        m.update(press(|i| i.confirm = true), None, &mut c);
        assert!(matches!(m.screen, Screen::Rebind { .. }));
        assert_eq!(m.update(MenuInput::default(), Some("KeyF"), &mut c), Some(MenuAction::Changed));
        assert_eq!(c.key_of("attack"), "KeyF");
        m.update(press(|i| i.back = true), None, &mut c);
        assert_eq!(m.screen, Screen::Title);
        // Volumes stay in [0, 1].
        let mut m = Menu::new(Screen::Settings { from_title: false });
        m.selected = 4;
        for _ in 0..20 {
            m.update(press(|i| i.right = true), None, &mut c);
        }
        assert_eq!(c.master_volume, 1.0);
    }
}
