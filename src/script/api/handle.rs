//! The `self` handle a state script gets: one enemy during one call, its methods (what it
//! reads of itself and the hero, what it does, what it asks of the world, charged to the
//! call's budget), and its memory as a Lua table.

use std::cell::RefCell;
use std::collections::BTreeMap;

use glam::Vec3;
use mlua::{UserData, UserDataMethods, Value};

use super::values::{datum_from_lua, datum_to_lua, finite, CallData};
use crate::game::enemy::{
    Enemy, EnemyEvent, Kind, Message, Recipients, Senses, MAX_EVENTS, MAX_MEMORY_KEYS, MAX_NAME_BYTES,
};
use crate::game::names::try_intern;
use crate::game::surroundings::Surroundings;
use crate::script::errors::script_error;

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
                return Err(script_error(lua, "set_state needs a state name"));
            }
            if name.len() > MAX_NAME_BYTES {
                return Err(script_error(
                    lua,
                    format!("state name of {} bytes (the most is {MAX_NAME_BYTES})", name.len()),
                ));
            }
            c.e.set_state(&name);
            Ok(())
        });
        m.add_method_mut("move_toward_hero", |lua, c, speed: f32| at_hero(lua, c, "speed", speed, Enemy::move_toward));
        m.add_method_mut("move_away_from_hero", |lua, c, speed: f32| at_hero(lua, c, "speed", speed, Enemy::move_away));
        m.add_method_mut("move_home", |lua, c, speed: f32| {
            let s = finite(lua, "speed", speed)?;
            let (t, dt) = (c.e.home, c.dt);
            with_world(lua, STEER_UNITS, |w| w.move_to(&mut c.e, t, s, 0.3, dt).name())
        });
        m.add_method_mut("turn_toward_hero", |lua, c, rate: f32| at_hero(lua, c, "rate", rate, Enemy::turn_toward));
        m.add_method_mut("face_home", |lua, c, rate: f32| {
            let r = finite(lua, "rate", rate)?;
            let target = c.e.home + crate::game::hero::facing(c.e.home_yaw);
            let dt = c.dt;
            c.e.turn_toward(target, r, dt);
            Ok(())
        });
        m.add_method_mut("play", |lua, c, (clip, looping): (String, Option<bool>)| {
            // Clip names live as long as the program (a handful, interned once).
            let clip = try_intern(&clip).map_err(|m| script_error(lua, m))?;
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
            c.e.try_set_cooldown(&name, s).map_err(|m| script_error(lua, m))
        });
        m.add_method_mut("leap_to_hero", |lua, c, (flight, height): (f32, f32)| {
            let (f, h) = (finite(lua, "flight", flight)?, finite(lua, "height", height)?);
            let t = c.senses.hero_feet;
            c.e.leap_to(t, f.clamp(0.1, 3.0), h.clamp(0.0, 8.0));
            Ok(())
        });
        m.add_method_mut("sound", |lua, c, name: String| {
            let name = try_intern(&name).map_err(|m| script_error(lua, m))?;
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

/// A method that moves or turns the enemy relative to the hero this tick: `act` with the
/// hero's feet, `value` (named `what` in the error when it is not finite) and the tick's dt.
fn at_hero(
    lua: &mlua::Lua,
    c: &mut EnemyCtx,
    what: &str,
    value: f32,
    act: fn(&mut Enemy, Vec3, f32, f32),
) -> mlua::Result<()> {
    let v = finite(lua, what, value)?;
    let (t, dt) = (c.senses.hero_feet, c.dt);
    act(&mut c.e, t, v, dt);
    Ok(())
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
        return Err(script_error(lua, format!("more than {MAX_EVENTS} sounds, effects and shakes in one tick")));
    }
    c.e.events.push(ev);
    Ok(())
}
