//! The API state scripts see: the `self` handle's methods (one enemy, during one call) and the
//! `game` table. `API` is the one list of names, arguments and units: `check-scripts` checks
//! calls against it and the LuaLS stubs (`scripts/api/yamidama.lua`) are tested against it.

use std::cell::RefCell;
use std::collections::BTreeMap;

use glam::Vec3;
use mlua::{UserData, UserDataMethods, Value};

use crate::game::enemy::{
    Datum, Enemy, EnemyEvent, Kind, Message, Recipients, Senses, MAX_EVENTS, MAX_MEMORY_KEYS, MAX_NAME_BYTES,
    MAX_TEXT_BYTES,
};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// (table, name, arguments, returns, what it does). Table: "self" or "game".
pub const API: &[(&str, &str, &str, &str, &str)] = &[
    ("self", "state", "", "string", "the current state's name"),
    ("self", "state_time", "", "number", "seconds since the current state was entered"),
    ("self", "kind", "", "string", "the enemy's kind (its folder: soldier, boss, ...)"),
    ("self", "hp", "", "number", "hit points left"),
    ("self", "max_hp", "", "number", "hit points at full health"),
    ("self", "position", "", "number, number, number", "feet position x, y, z in metres"),
    ("self", "facing", "", "number", "facing angle in radians (0 looks along +Z)"),
    ("self", "distance_to_hero", "", "number", "horizontal distance to the hero in metres"),
    ("self", "direction_to_hero", "", "number, number", "unit horizontal direction to the hero (x, z)"),
    ("self", "distance_to_home", "", "number", "horizontal distance to the spawn point in metres"),
    ("self", "animation_done", "", "boolean", "the running one-shot clip has played through"),
    ("self", "cooldown_ready", "name: string", "boolean", "the named cooldown has run out (or was never set)"),
    ("self", "set_state", "name: string", "", "change state after this update (the engine runs exit and enter)"),
    (
        "self",
        "move_toward_hero",
        "speed: number",
        "",
        "move towards the hero this tick at speed m/s, turning to face it",
    ),
    ("self", "move_away_from_hero", "speed: number", "", "move away from the hero this tick at speed m/s"),
    (
        "self",
        "move_home",
        "speed: number",
        "string",
        "walk back to the spawn point at speed m/s along a path: as move_to",
    ),
    ("self", "turn_toward_hero", "rate: number", "", "turn towards the hero at rate rad/s this tick"),
    ("self", "face_home", "rate: number", "", "turn to the spawn's facing at rate rad/s this tick"),
    ("self", "play", "clip: string, loop: boolean", "", "play an animation clip (looping or once)"),
    (
        "self",
        "attack",
        "name: string",
        "boolean",
        "start the named attack of the kind's attacks.toml (slash, swipe, jump): clip, speed, hit box, damage; a kind in a token pool takes a token first, and without one the attack does not start (false)",
    ),
    ("self", "attack_done", "", "boolean", "no attack is running (the last one finished)"),
    ("self", "set_cooldown", "name: string, seconds: number", "", "start a named cooldown"),
    (
        "self",
        "leap_to_hero",
        "flight: number, height: number",
        "",
        "leap to where the hero stands: airborne flight s, height m",
    ),
    ("self", "sound", "name: string", "", "play a sound at the enemy (footstep, swing, hit, boss_roar, ...)"),
    ("self", "effect", "name: string", "", "spawn an effect at the enemy (sparks)"),
    ("self", "shake", "amount: number", "", "shake the camera (0..1, decaying)"),
    ("self", "has_tag", "name: string", "boolean", "the current state has this tag (its table's tags list)"),
    (
        "self",
        "memory",
        "",
        "table",
        "this enemy's own table, kept across states and hot reloads: numbers, strings and booleans under string keys (64 keys, texts of 256 bytes)",
    ),
    (
        "self",
        "start_timer",
        "name: string, seconds: number",
        "",
        "start (or restart) a named timer: on_event(name) runs when it runs out (timers outlive states)",
    ),
    ("self", "cancel_timer", "name: string", "", "stop a named timer without its event"),
    (
        "self",
        "setting",
        "name: string",
        "any",
        "a setting of the kind's kind.toml [settings] (number, integer, boolean or string); unknown names are errors",
    ),
    (
        "self",
        "broadcast",
        "name: string, data: any, radius: number",
        "",
        "send on_event(name, data) to the other enemies within radius m, on their next turn (data: nil, number, string, boolean)",
    ),
    ("self", "id", "", "integer", "this enemy's id (spawn order from 1; others send to it by this)"),
    (
        "self",
        "can_see_hero",
        "",
        "boolean",
        "a clear line from its eyes to the hero through the level and closed gates (other enemies do not block it)",
    ),
    (
        "self",
        "unseen_for",
        "",
        "number",
        "seconds since it last saw the hero, looking now (0 when it sees it, math.huge when it never has)",
    ),
    ("self", "can_see", "x: number, y: number, z: number", "boolean", "a clear line from its eyes to the point"),
    (
        "self",
        "angle_to_hero",
        "",
        "number",
        "radians between where it faces and the hero (0 straight ahead, pi behind)",
    ),
    (
        "self",
        "nearby",
        "radius: number",
        "table",
        "the other live enemies within radius m (at most 50), nearest first, at most 16: {id, kind, distance, state, hp, tags, token, x, y, z} each",
    ),
    (
        "self",
        "move_to",
        "x: number, y: number, z: number, speed: number",
        "string",
        "walk there at speed m/s along a path around walls and pillars: moving, arrived, unreachable (as near as it can) or waiting (paths are busy this tick)",
    ),
    (
        "self",
        "move_to_hero",
        "speed: number, [stop: number]",
        "string",
        "chase the hero along a path, stopping stop m short (default 1.2): as move_to",
    ),
    (
        "self",
        "strafe",
        "direction: number, speed: number",
        "boolean",
        "step sideways around the hero facing it (direction 1 anticlockwise, -1 clockwise); false when a wall is in the way",
    ),
    (
        "self",
        "circle_hero",
        "radius: number, speed: number",
        "boolean",
        "circle the hero at radius m facing it, turning back at walls, keeping apart from other enemies",
    ),
    (
        "self",
        "keep_away",
        "distance: number, speed: number",
        "boolean",
        "back away from the hero, facing it, until distance m; true once that far",
    ),
    (
        "self",
        "take_token",
        "",
        "boolean",
        "take an attack token of its kind's pool (ai/tokens.toml) if one is free; true if it holds one (always, for a kind in no pool)",
    ),
    ("self", "has_token", "", "boolean", "it holds an attack token"),
    (
        "self",
        "release_token",
        "",
        "",
        "give its token back now (the engine does after 1.5 s without attacking, and at death)",
    ),
    (
        "self",
        "send",
        "id: integer, name: string, data: any",
        "",
        "send on_event(name, data, from) to one enemy by id, on its next turn",
    ),
    (
        "self",
        "send_kind",
        "kind: string, name: string, data: any",
        "",
        "send on_event(name, data, from) to every other enemy of a kind, on their next turn",
    ),
    ("self", "despawn", "", "", "take this enemy out of the game after its turn (no body, not drawn)"),
    ("game", "hero_alive", "", "boolean", "the hero is alive"),
    ("game", "hero_rolling", "", "boolean", "the hero is rolling"),
    ("game", "hero_attacking", "", "boolean", "the hero is swinging"),
    ("game", "hero_position", "", "number, number, number", "the hero's feet x, y, z in metres"),
    (
        "game",
        "spawn",
        "kind: string, x: number, y: number, z: number, [yaw: number]",
        "integer, string",
        "spawn an enemy of a kind there (yaw in radians, as self:facing) after this tick: its id; or nil and why not (its kind.toml's spawn_slots bound how many are in the game at once, 4 spawns a tick, the point must be floor)",
    ),
    ("game", "hero_state", "", "string", "what the hero does: free, roll, attack, hit (staggered), drink or dead"),
    ("game", "hero_hp", "", "number", "the hero's hit points"),
    (
        "game",
        "tokens",
        "pool: string",
        "integer, integer",
        "an attack-token pool's tokens in use and its budget (0, 0 for an unknown pool)",
    ),
    (
        "game",
        "random",
        "[m: integer, [n: integer]]",
        "number",
        "the seeded generator, as math.random (which it replaces)",
    ),
    ("game", "log", "message: string", "", "write a line to the game's log"),
];

/// One enemy during one script call: its state (copied in and back), what it senses, its
/// kind's settings, and its memory as a Lua table once the script touches `self.memory`.
pub struct EnemyCtx {
    pub e: Enemy,
    pub senses: Senses,
    pub durations: crate::game::enemy::ClipLengths,
    pub dt: f32,
    memory: RefCell<Option<mlua::Table>>,
}

impl EnemyCtx {
    pub fn new(e: Enemy, senses: Senses, durations: crate::game::enemy::ClipLengths, dt: f32) -> EnemyCtx {
        EnemyCtx { e, senses, durations, dt, memory: RefCell::new(None) }
    }

    /// Copies `self.memory` back into the enemy, if the script touched it: string keys and
    /// plain values only, bounded. An error names the offending key.
    pub fn take_memory(&mut self) -> Result<(), String> {
        let Some(t) = self.memory.get_mut().take() else { return Ok(()) };
        let mut out = BTreeMap::new();
        for pair in t.pairs::<Value, Value>() {
            let (k, v) = pair.map_err(|e| e.to_string())?;
            let Value::String(k) = k else {
                return Err(format!("self:memory(): keys must be strings, not {}", k.type_name()));
            };
            let k = k.to_string_lossy();
            if k.len() > MAX_NAME_BYTES {
                return Err(format!("self:memory(): a key of {} bytes (the most is {MAX_NAME_BYTES})", k.len()));
            }
            let d = datum_from_lua(&v).map_err(|m| format!("self:memory().{k}: {m}"))?;
            if let Some(d) = d {
                if out.len() >= MAX_MEMORY_KEYS {
                    return Err(format!("self:memory(): more than {MAX_MEMORY_KEYS} keys"));
                }
                out.insert(k, d);
            }
        }
        self.e.memory = out;
        Ok(())
    }
}

/// A Lua value as plain data: nil is None; tables, functions and the rest are errors.
pub fn datum_from_lua(v: &Value) -> Result<Option<Datum>, String> {
    Ok(Some(match v {
        Value::Nil => return Ok(None),
        Value::Boolean(b) => Datum::Bool(*b),
        Value::Integer(i) => Datum::Int(*i),
        Value::Number(x) if x.is_finite() => Datum::Num(*x),
        Value::Number(x) => return Err(format!("{x} is not a finite number")),
        Value::String(s) => {
            let b = s.as_bytes();
            if b.len() > MAX_TEXT_BYTES {
                return Err(format!("a string of {} bytes (the most is {MAX_TEXT_BYTES})", b.len()));
            }
            Datum::Text(s.to_string_lossy())
        }
        other => return Err(format!("a {} (only numbers, strings and booleans are kept)", other.type_name())),
    }))
}

pub fn datum_to_lua(lua: &mlua::Lua, d: Option<&Datum>) -> mlua::Result<Value> {
    Ok(match d {
        None => Value::Nil,
        Some(Datum::Bool(b)) => Value::Boolean(*b),
        Some(Datum::Int(i)) => Value::Integer(*i),
        Some(Datum::Num(x)) => Value::Number(*x),
        Some(Datum::Text(t)) => Value::String(lua.create_string(t)?),
    })
}

/// Where the calling script is (`path:line`), for errors raised on the Rust side.
pub fn here(lua: &mlua::Lua) -> String {
    lua.inspect_stack(1, |d| {
        let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
        format!("{src}:{}", d.current_line().unwrap_or(0))
    })
    .unwrap_or_else(|| "?".into())
}

fn finite(lua: &mlua::Lua, what: &str, v: f32) -> mlua::Result<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(mlua::Error::RuntimeError(format!("{}: {what} must be a finite number, got {v}", here(lua))))
    }
}

fn script_error(lua: &mlua::Lua, m: impl std::fmt::Display) -> mlua::Error {
    mlua::Error::RuntimeError(format!("{}: {m}", here(lua)))
}

impl UserData for EnemyCtx {
    fn add_methods<M: UserDataMethods<Self>>(m: &mut M) {
        m.add_method("state", |_, c, ()| Ok(c.e.state.clone()));
        m.add_method("state_time", |_, c, ()| Ok(c.e.state_time));
        m.add_method("kind", |_, c, ()| Ok(c.e.kind.name()));
        m.add_method("hp", |_, c, ()| Ok(c.e.hp));
        m.add_method("max_hp", |_, c, ()| Ok(c.e.kind.max_hp()));
        m.add_method("position", |_, c, ()| Ok((c.e.feet.x, c.e.feet.y, c.e.feet.z)));
        m.add_method("facing", |_, c, ()| Ok(c.e.yaw));
        m.add_method("distance_to_hero", |_, c, ()| Ok(c.e.distance_to(c.senses.hero_feet)));
        m.add_method("direction_to_hero", |_, c, ()| {
            let d = c.e.direction_to(c.senses.hero_feet);
            Ok((d.x, d.z))
        });
        m.add_method("distance_to_home", |_, c, ()| Ok(c.e.distance_to(c.e.home)));
        m.add_method("animation_done", |_, c, ()| Ok(c.e.animation_done(&c.durations)));
        // Borrowed names (no copy): these run every tick.
        m.add_method("cooldown_ready", |_, c, name: mlua::LuaString| Ok(c.e.cooldown_ready(&name.to_str()?)));
        m.add_method("attack_done", |_, c, ()| Ok(c.e.attack.as_ref().is_none_or(|a| a.done())));
        m.add_method_mut("set_state", |lua, c, name: String| {
            if name.is_empty() {
                return Err(mlua::Error::RuntimeError(format!("{}: set_state needs a state name", here(lua))));
            }
            if name.len() > MAX_NAME_BYTES {
                return Err(mlua::Error::RuntimeError(format!(
                    "{}: state name of {} bytes (the most is {MAX_NAME_BYTES})",
                    here(lua),
                    name.len()
                )));
            }
            c.e.set_state(&name);
            Ok(())
        });
        m.add_method_mut("move_toward_hero", |lua, c, speed: f32| {
            let s = finite(lua, "speed", speed)?;
            let (t, dt) = (c.senses.hero_feet, c.dt);
            c.e.move_toward(t, s, dt);
            Ok(())
        });
        m.add_method_mut("move_away_from_hero", |lua, c, speed: f32| {
            let s = finite(lua, "speed", speed)?;
            let (t, dt) = (c.senses.hero_feet, c.dt);
            c.e.move_away(t, s, dt);
            Ok(())
        });
        m.add_method_mut("move_home", |lua, c, speed: f32| {
            let s = finite(lua, "speed", speed)?;
            let (t, dt) = (c.e.home, c.dt);
            with_world(lua, STEER_UNITS, |w| w.move_to(&mut c.e, t, s, 0.3, dt).name())
        });
        m.add_method_mut("turn_toward_hero", |lua, c, rate: f32| {
            let r = finite(lua, "rate", rate)?;
            let (t, dt) = (c.senses.hero_feet, c.dt);
            c.e.turn_toward(t, r, dt);
            Ok(())
        });
        m.add_method_mut("face_home", |lua, c, rate: f32| {
            let r = finite(lua, "rate", rate)?;
            let target = c.e.home + crate::game::hero::facing(c.e.home_yaw);
            let dt = c.dt;
            c.e.turn_toward(target, r, dt);
            Ok(())
        });
        m.add_method_mut("play", |lua, c, (clip, looping): (String, Option<bool>)| {
            // Clip names live as long as the program (a handful, interned once).
            let clip = try_intern(&clip).map_err(|m| mlua::Error::RuntimeError(format!("{}: {m}", here(lua))))?;
            c.e.play(clip, looping.unwrap_or(false));
            Ok(())
        });
        m.add_method_mut("attack", |lua, c, name: String| {
            if !c.e.attacks.contains_key(name.as_str()) {
                // The error names the kind's attacks.
                return c.e.start_attack(&name).map_err(|m| script_error(lua, m));
            }
            with_world(lua, TOKEN_UNITS, |w| w.take_token(&mut c.e))?;
            c.e.start_attack(&name).map_err(|m| script_error(lua, m))
        });
        m.add_method("id", |_, c, ()| Ok(c.e.id));
        m.add_method_mut("can_see_hero", |lua, c, ()| with_world(lua, RAY_UNITS, |w| w.sees_hero(&mut c.e)));
        m.add_method_mut("unseen_for", |lua, c, ()| with_world(lua, RAY_UNITS, |w| w.unseen_for(&mut c.e)));
        m.add_method_mut("can_see", |lua, c, (x, y, z): (f32, f32, f32)| {
            let p = Vec3::new(finite(lua, "x", x)?, finite(lua, "y", y)?, finite(lua, "z", z)?);
            with_world(lua, RAY_UNITS, |w| w.sees_point(&c.e, p))
        });
        m.add_method("angle_to_hero", |_, c, ()| {
            let d = c.e.direction_to(c.senses.hero_feet);
            if d == Vec3::ZERO {
                return Ok(0.0);
            }
            Ok(crate::game::hero::facing(c.e.yaw).dot(d).clamp(-1.0, 1.0).acos())
        });
        m.add_method("nearby", |lua, c, radius: f32| {
            let r = finite(lua, "radius", radius)?;
            let list = lua.create_table()?;
            let found: Vec<(crate::game::surroundings::Neighbour, f32)> =
                with_world(lua, LIST_UNITS, |w| w.nearby(&c.e, r).into_iter().map(|(n, d)| (n.clone(), d)).collect())?;
            with_world(lua, LIST_ENTRY_UNITS * found.len() as u64, |_| ())?;
            for (i, (n, d)) in found.into_iter().enumerate() {
                let t = lua.create_table()?;
                t.raw_set("id", n.id)?;
                t.raw_set("kind", n.kind.name())?;
                t.raw_set("distance", d)?;
                t.raw_set("state", &*n.state)?;
                t.raw_set("hp", n.hp)?;
                t.raw_set("token", n.token)?;
                t.raw_set("tags", lua.create_sequence_from(n.tags.iter().copied())?)?;
                t.raw_set("x", n.feet.x)?;
                t.raw_set("y", n.feet.y)?;
                t.raw_set("z", n.feet.z)?;
                list.raw_set(i + 1, t)?;
            }
            Ok(list)
        });
        m.add_method_mut("move_to", |lua, c, (x, y, z, speed): (f32, f32, f32, f32)| {
            let p = Vec3::new(finite(lua, "x", x)?, finite(lua, "y", y)?, finite(lua, "z", z)?);
            let s = finite(lua, "speed", speed)?;
            let dt = c.dt;
            with_world(lua, STEER_UNITS, |w| w.move_to(&mut c.e, p, s, 0.3, dt).name())
        });
        m.add_method_mut("move_to_hero", |lua, c, (speed, stop): (f32, Option<f32>)| {
            let s = finite(lua, "speed", speed)?;
            let stop = finite(lua, "stop", stop.unwrap_or(1.2))?.clamp(0.0, 50.0);
            let (t, dt) = (c.senses.hero_feet, c.dt);
            with_world(lua, STEER_UNITS, |w| w.move_to(&mut c.e, t, s, stop, dt).name())
        });
        m.add_method_mut("strafe", |lua, c, (direction, speed): (f32, f32)| {
            let (d, s) = (finite(lua, "direction", direction)?, finite(lua, "speed", speed)?);
            let dt = c.dt;
            with_world(lua, STEER_UNITS, |w| w.strafe(&mut c.e, d, s, dt))
        });
        m.add_method_mut("circle_hero", |lua, c, (radius, speed): (f32, f32)| {
            let (r, s) = (finite(lua, "radius", radius)?.clamp(0.0, 50.0), finite(lua, "speed", speed)?);
            let dt = c.dt;
            with_world(lua, STEER_UNITS, |w| w.circle_hero(&mut c.e, r, s, dt))
        });
        m.add_method_mut("keep_away", |lua, c, (distance, speed): (f32, f32)| {
            let (d, s) = (finite(lua, "distance", distance)?.clamp(0.0, 50.0), finite(lua, "speed", speed)?);
            let dt = c.dt;
            with_world(lua, STEER_UNITS, |w| w.keep_away(&mut c.e, d, s, dt))
        });
        m.add_method_mut("take_token", |lua, c, ()| with_world(lua, TOKEN_UNITS, |w| w.take_token(&mut c.e)));
        m.add_method("has_token", |_, c, ()| Ok(c.e.token.is_some()));
        m.add_method_mut("release_token", |lua, c, ()| with_world(lua, TOKEN_UNITS, |w| w.release_token(&mut c.e)));
        m.add_method_mut("send", |lua, c, (id, name, data): (u32, String, Value)| {
            send(lua, c, Recipients::One(id), name, data)
        });
        m.add_method_mut("send_kind", |lua, c, (kind, name, data): (String, String, Value)| {
            let Some(k) = Kind::from_spawn(&kind) else {
                return Err(script_error(lua, format!("send_kind: no enemy kind '{kind}'")));
            };
            send(lua, c, Recipients::Kind(k), name, data)
        });
        m.add_method_mut("despawn", |_, c, ()| {
            c.e.despawn_requested = true;
            Ok(())
        });
        m.add_method_mut("set_cooldown", |lua, c, (name, seconds): (String, f32)| {
            let s = finite(lua, "seconds", seconds)?;
            c.e.try_set_cooldown(&name, s).map_err(|m| mlua::Error::RuntimeError(format!("{}: {m}", here(lua))))
        });
        m.add_method_mut("leap_to_hero", |lua, c, (flight, height): (f32, f32)| {
            let (f, h) = (finite(lua, "flight", flight)?, finite(lua, "height", height)?);
            let t = c.senses.hero_feet;
            c.e.leap_to(t, f.clamp(0.1, 3.0), h.clamp(0.0, 8.0));
            Ok(())
        });
        m.add_method_mut("sound", |lua, c, name: String| {
            let name = try_intern(&name).map_err(|m| mlua::Error::RuntimeError(format!("{}: {m}", here(lua))))?;
            push_event(lua, c, EnemyEvent::Sound(name))
        });
        m.add_method_mut("effect", |lua, c, _name: String| push_event(lua, c, EnemyEvent::Sparks));
        m.add_method("has_tag", |_, c, name: mlua::LuaString| Ok(c.e.has_tag(&name.to_str()?)));
        // A method, not a field: a userdata with fields gets a Lua-side __index that every
        // other method call would pay for (and the budget would count).
        m.add_method("memory", |lua, c, ()| {
            if let Some(t) = c.memory.borrow().as_ref() {
                return Ok(t.clone());
            }
            let t = lua.create_table()?;
            for (k, v) in &c.e.memory {
                t.raw_set(k.as_str(), datum_to_lua(lua, Some(v))?)?;
            }
            *c.memory.borrow_mut() = Some(t.clone());
            Ok(t)
        });
        m.add_method_mut("start_timer", |lua, c, (name, seconds): (mlua::LuaString, f32)| {
            c.e.start_timer(&name.to_str()?, seconds).map_err(|m| script_error(lua, m))
        });
        m.add_method_mut("cancel_timer", |_, c, name: String| {
            c.e.cancel_timer(&name);
            Ok(())
        });
        m.add_method("setting", |lua, c, name: String| match c.e.settings.get(&name) {
            Some(d) => datum_to_lua(lua, Some(d)),
            None => {
                let known: Vec<&str> = c.e.settings.keys().map(String::as_str).collect();
                Err(script_error(
                    lua,
                    format!(
                        "no setting '{name}' in {}'s kind.toml [settings] (it has: {})",
                        c.e.kind.name(),
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    ),
                ))
            }
        });
        m.add_method_mut("broadcast", |lua, c, (name, data, radius): (String, Value, f32)| {
            let radius = finite(lua, "radius", radius)?.clamp(0.0, 1000.0);
            send(lua, c, Recipients::Nearby(radius), name, data)
        });
        m.add_method_mut("shake", |lua, c, amount: f32| {
            let a = finite(lua, "amount", amount)?;
            push_event(lua, c, EnemyEvent::Shake(a.clamp(0.0, 1.0)))
        });
    }
}

/// A message from a script (`broadcast`, `send`, `send_kind`): a short name and plain data,
/// at most MAX_EVENTS per enemy and tick.
fn send(lua: &mlua::Lua, c: &mut EnemyCtx, to: Recipients, name: String, data: Value) -> mlua::Result<()> {
    if name.is_empty() || name.len() > MAX_NAME_BYTES {
        return Err(script_error(lua, format!("a message needs an event name of 1 to {MAX_NAME_BYTES} bytes")));
    }
    let data = datum_from_lua(&data).map_err(|m| script_error(lua, format!("message data: {m}")))?;
    if c.e.outbox.len() >= MAX_EVENTS {
        return Err(script_error(lua, format!("more than {MAX_EVENTS} messages in one tick")));
    }
    c.e.outbox.push(Message { name, data, to });
    Ok(())
}

/// What asking the world costs a call's budget (units; an instruction is one): about what
/// the work takes next to the VM's instructions, so a loop of rays or searches runs out of
/// budget as soon as a loop of arithmetic would take as long.
const RAY_UNITS: u64 = 200;
const STEER_UNITS: u64 = 100;
const LIST_UNITS: u64 = 50;
const LIST_ENTRY_UNITS: u64 = 20;
const TOKEN_UNITS: u64 = 20;

/// Runs `f` on the world as enemies see it, which the engine lends each call, after charging
/// `units` to the call's budget; the path search `f` makes is charged too, by its expansions.
fn with_world<R>(lua: &mlua::Lua, units: u64, f: impl FnOnce(&mut Surroundings) -> R) -> mlua::Result<R> {
    let mut data = lua
        .app_data_mut::<CallData>()
        .ok_or_else(|| mlua::Error::RuntimeError("the world exists only while the game calls a script".into()))?;
    data.meter.charge(lua, units)?;
    let spent = data.world.paths.spent;
    let r = f(&mut data.world);
    let searched = data.world.paths.spent.saturating_sub(spent) as u64;
    if searched > 0 {
        // After the fact (the search is bounded by itself): a call that searched a lot has
        // that much less left.
        let _ = data.meter.charge(lua, searched.min(data.meter.left()));
    }
    Ok(r)
}

/// An event from a script, at most MAX_EVENTS per enemy and tick (the world drains them).
fn push_event(lua: &mlua::Lua, c: &mut EnemyCtx, ev: EnemyEvent) -> mlua::Result<()> {
    if c.e.events.len() >= MAX_EVENTS {
        return Err(mlua::Error::RuntimeError(format!(
            "{}: more than {MAX_EVENTS} sounds, effects and shakes in one tick",
            here(lua)
        )));
    }
    c.e.events.push(ev);
    Ok(())
}

/// Distinct names `intern` keeps (they live as long as the program).
pub const MAX_INTERNED: usize = 1024;

/// Interns a short name (clip, sound, kind) as a `&'static str`: the engine keys clips and
/// sounds by static names; scripts name a small, fixed set of them. Bounded in count
/// (MAX_INTERNED) and length (MAX_NAME_BYTES), so a script inventing names cannot grow it.
pub fn try_intern(s: &str) -> Result<&'static str, String> {
    use std::sync::{Mutex, OnceLock};
    static NAMES: OnceLock<Mutex<Vec<&'static str>>> = OnceLock::new();
    if s.len() > MAX_NAME_BYTES {
        return Err(format!("name of {} bytes (the most is {MAX_NAME_BYTES})", s.len()));
    }
    let names = NAMES.get_or_init(|| Mutex::new(Vec::new()));
    let mut names = names.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(n) = names.iter().find(|n| **n == s) {
        return Ok(n);
    }
    if names.len() >= MAX_INTERNED {
        return Err(format!("more than {MAX_INTERNED} distinct clip and sound names"));
    }
    let leaked: &'static str = Box::leak(s.to_string().into_boxed_str());
    names.push(leaked);
    Ok(leaked)
}

/// The hero as `game.*` reads it, and the generator `game.random` and `math.random` use,
/// set for the duration of a call.
pub struct CallData {
    pub senses: Senses,
    pub rng: Rng,
    /// Log lines written in this call (they are capped).
    pub log_lines: u32,
    /// The world as enemies see it (lent for the call: sight, paths, the others, tokens).
    pub world: Surroundings,
    /// The call's budget: the calls that ask the world for work (rays, paths, lists) are
    /// charged to it, so a loop of them is bounded like any other loop.
    pub meter: std::sync::Arc<super::budget::Meter>,
}

pub fn hero_position(s: &Senses) -> (f32, f32, f32) {
    let p: Vec3 = s.hero_feet;
    (p.x, p.y, p.z)
}

/// The LuaLS type stubs (`scripts/api/yamidama.lua`), made from `API` so they cannot drift
/// (a test compares the committed file with this).
pub fn stubs() -> String {
    let mut s = String::from(
        "---@meta\n-- YAMIDAMA's state-script API, for editors with the Lua language server (LuaLS).\n\
         -- Generated from src/script/api.rs: `yamidama check-scripts --stubs > scripts/api/yamidama.lua`.\n\n\
         ---@class Enemy\n",
    );
    s.push_str("local Enemy = {}\n\n");
    let lua_type = |t: &str| match t.trim() {
        "number" => "number",
        "string" => "string",
        "boolean" => "boolean",
        "integer" => "integer",
        "table" => "table",
        _ => "any",
    };
    for (table, name, args, returns, what) in API {
        s.push_str(&format!("--- {what}\n"));
        let mut params = Vec::new();
        // A parameter is optional from the `[` before it to its `]`.
        let mut depth = 0usize;
        for a in args.split(',').map(str::trim).filter(|a| !a.is_empty()) {
            depth += a.matches('[').count();
            let optional = depth > 0;
            depth = depth.saturating_sub(a.matches(']').count());
            let a = a.trim_matches(|c| c == '[' || c == ']');
            if let Some((n, t)) = a.split_once(':') {
                s.push_str(&format!("---@param {}{} {}\n", n.trim(), if optional { "?" } else { "" }, lua_type(t)));
                params.push(n.trim().to_string());
            }
        }
        for r in returns.split(',').map(str::trim).filter(|r| !r.is_empty()) {
            s.push_str(&format!("---@return {}\n", lua_type(r)));
        }
        let owner = if *table == "self" { "Enemy:" } else { "game." };
        s.push_str(&format!("function {owner}{name}({}) end\n\n", params.join(", ")));
    }
    s.insert_str(s.find("---@class Enemy").unwrap_or(0), "game = {}\n\n");
    s.push_str("---@class StateScript\n");
    for (name, args, what) in super::STATE_FUNCTIONS {
        let optional = if *name == "update" { "" } else { "?" };
        s.push_str(&format!("---@field {name}{optional} fun({args}) {what}\n"));
    }
    for (name, ty, what) in STATE_FIELDS {
        s.push_str(&format!("---@field {name}? {ty} {what}\n"));
    }
    s
}

/// The data fields of a state table (beside its functions, `STATE_FUNCTIONS`).
pub const STATE_FIELDS: &[(&str, &str, &str)] = &[
    ("tags", "string[]", "the state's tags: busy (hits do not stagger), invulnerable (hits do not land), or your own"),
    (
        "timeline",
        "{[1]: number, [2]: fun(self: Enemy)}[]",
        "actions at seconds into the state, each once per entry: {{0.45, function(self) ... end}}",
    ),
];

/// The API reference as a Markdown table (docs/modding.md embeds it; a test checks it).
pub fn reference_table() -> String {
    let mut s = String::from("| call | arguments | returns | what it does |\n| --- | --- | --- | --- |\n");
    for (table, name, args, returns, what) in API {
        let call = if *table == "self" { format!("`self:{name}`") } else { format!("`game.{name}`") };
        let args = if args.is_empty() { "-".to_string() } else { format!("`{args}`") };
        let returns = if returns.is_empty() { "-".to_string() } else { returns.to_string() };
        s.push_str(&format!("| {call} | {args} | {returns} | {what} |\n"));
    }
    s.push_str("\nA state file returns a table with these functions (only `update` is required) and fields:\n\n");
    s.push_str("| in the state table | arguments | what it is |\n| --- | --- | --- |\n");
    for (name, args, what) in super::STATE_FUNCTIONS {
        s.push_str(&format!("| `{name}` | `{args}` | {what} |\n"));
    }
    for (name, ty, what) in STATE_FIELDS {
        s.push_str(&format!("| `{name}` | `{}` | {what} |\n", ty.replace('|', "\\|")));
    }
    s
}
