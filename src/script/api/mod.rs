//! The API state scripts see: the `self` handle's methods (one enemy, during one call) and the
//! `game` table. `API` is the one list of names, arguments and units: `check-scripts` checks
//! calls against it and the LuaLS stubs (`scripts/api/yamidama.lua`) are tested against it.
//!
//! The list and what is made from it (the stubs, the reference table) are here; the `self`
//! handle in `handle`, and the values that cross between a script and the engine in `values`.

mod handle;
mod values;

pub use handle::EnemyCtx;
pub use values::{datum_from_lua, datum_to_lua, hero_position, CallData};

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

/// The LuaLS type stubs (`scripts/api/yamidama.lua`), made from `API` so they cannot drift
/// (a test compares the committed file with this).
pub fn stubs() -> String {
    let mut s = String::from(
        "---@meta\n-- YAMIDAMA's state-script API, for editors with the Lua language server (LuaLS).\n\
         -- Generated from src/script/api/mod.rs: `yamidama check-scripts --stubs > scripts/api/yamidama.lua`.\n\n\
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
