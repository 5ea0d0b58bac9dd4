---@meta
-- YAMIDAMA's state-script API, for editors with the Lua language server (LuaLS).
-- Generated from src/script/api/mod.rs: `yamidama check-scripts --stubs > scripts/api/yamidama.lua`.

game = {}

---@class Enemy
local Enemy = {}

--- the current state's name
---@return string
function Enemy:state() end

--- seconds since the current state was entered
---@return number
function Enemy:state_time() end

--- the enemy's kind (its folder: soldier, boss, ...)
---@return string
function Enemy:kind() end

--- hit points left
---@return number
function Enemy:hp() end

--- hit points at full health
---@return number
function Enemy:max_hp() end

--- feet position x, y, z in metres
---@return number
---@return number
---@return number
function Enemy:position() end

--- facing angle in radians (0 looks along +Z)
---@return number
function Enemy:facing() end

--- horizontal distance to the hero in metres
---@return number
function Enemy:distance_to_hero() end

--- unit horizontal direction to the hero (x, z)
---@return number
---@return number
function Enemy:direction_to_hero() end

--- horizontal distance to the spawn point in metres
---@return number
function Enemy:distance_to_home() end

--- the running one-shot clip has played through
---@return boolean
function Enemy:animation_done() end

--- the named cooldown has run out (or was never set)
---@param name string
---@return boolean
function Enemy:cooldown_ready(name) end

--- change state after this update (the engine runs exit and enter)
---@param name string
function Enemy:set_state(name) end

--- move towards the hero this tick at speed m/s, turning to face it
---@param speed number
function Enemy:move_toward_hero(speed) end

--- move away from the hero this tick at speed m/s
---@param speed number
function Enemy:move_away_from_hero(speed) end

--- walk back to the spawn point at speed m/s along a path: as move_to
---@param speed number
---@return string
function Enemy:move_home(speed) end

--- turn towards the hero at rate rad/s this tick
---@param rate number
function Enemy:turn_toward_hero(rate) end

--- turn to the spawn's facing at rate rad/s this tick
---@param rate number
function Enemy:face_home(rate) end

--- play an animation clip (looping or once)
---@param clip string
---@param loop boolean
function Enemy:play(clip, loop) end

--- start the named attack of the kind's attacks.toml (slash, swipe, jump): clip, speed, hit box, damage; a kind in a token pool takes a token first, and without one the attack does not start (false)
---@param name string
---@return boolean
function Enemy:attack(name) end

--- no attack is running (the last one finished)
---@return boolean
function Enemy:attack_done() end

--- start a named cooldown
---@param name string
---@param seconds number
function Enemy:set_cooldown(name, seconds) end

--- leap to where the hero stands: airborne flight s, height m
---@param flight number
---@param height number
function Enemy:leap_to_hero(flight, height) end

--- play a sound at the enemy (footstep, swing, hit, boss_roar, ...)
---@param name string
function Enemy:sound(name) end

--- spawn an effect at the enemy (sparks)
---@param name string
function Enemy:effect(name) end

--- shake the camera (0..1, decaying)
---@param amount number
function Enemy:shake(amount) end

--- the current state has this tag (its table's tags list)
---@param name string
---@return boolean
function Enemy:has_tag(name) end

--- this enemy's own table, kept across states and hot reloads: numbers, strings and booleans under string keys (64 keys, texts of 256 bytes)
---@return table
function Enemy:memory() end

--- start (or restart) a named timer: on_event(name) runs when it runs out (timers outlive states)
---@param name string
---@param seconds number
function Enemy:start_timer(name, seconds) end

--- stop a named timer without its event
---@param name string
function Enemy:cancel_timer(name) end

--- a setting of the kind's kind.toml [settings] (number, integer, boolean or string); unknown names are errors
---@param name string
---@return any
function Enemy:setting(name) end

--- send on_event(name, data) to the other enemies within radius m, on their next turn (data: nil, number, string, boolean)
---@param name string
---@param data any
---@param radius number
function Enemy:broadcast(name, data, radius) end

--- this enemy's id (spawn order from 1; others send to it by this)
---@return integer
function Enemy:id() end

--- a clear line from its eyes to the hero through the level and closed gates (other enemies do not block it)
---@return boolean
function Enemy:can_see_hero() end

--- seconds since it last saw the hero, looking now (0 when it sees it, math.huge when it never has)
---@return number
function Enemy:unseen_for() end

--- a clear line from its eyes to the point
---@param x number
---@param y number
---@param z number
---@return boolean
function Enemy:can_see(x, y, z) end

--- radians between where it faces and the hero (0 straight ahead, pi behind)
---@return number
function Enemy:angle_to_hero() end

--- the other live enemies within radius m (at most 50), nearest first, at most 16: {id, kind, distance, state, hp, tags, token, x, y, z} each
---@param radius number
---@return table
function Enemy:nearby(radius) end

--- walk there at speed m/s along a path around walls and pillars: moving, arrived, unreachable (as near as it can) or waiting (paths are busy this tick)
---@param x number
---@param y number
---@param z number
---@param speed number
---@return string
function Enemy:move_to(x, y, z, speed) end

--- chase the hero along a path, stopping stop m short (default 1.2): as move_to
---@param speed number
---@param stop? number
---@return string
function Enemy:move_to_hero(speed, stop) end

--- step sideways around the hero facing it (direction 1 anticlockwise, -1 clockwise); false when a wall is in the way
---@param direction number
---@param speed number
---@return boolean
function Enemy:strafe(direction, speed) end

--- circle the hero at radius m facing it, turning back at walls, keeping apart from other enemies
---@param radius number
---@param speed number
---@return boolean
function Enemy:circle_hero(radius, speed) end

--- back away from the hero, facing it, until distance m; true once that far
---@param distance number
---@param speed number
---@return boolean
function Enemy:keep_away(distance, speed) end

--- take an attack token of its kind's pool (ai/tokens.toml) if one is free; true if it holds one (always, for a kind in no pool)
---@return boolean
function Enemy:take_token() end

--- it holds an attack token
---@return boolean
function Enemy:has_token() end

--- give its token back now (the engine does after 1.5 s without attacking, and at death)
function Enemy:release_token() end

--- send on_event(name, data, from) to one enemy by id, on its next turn
---@param id integer
---@param name string
---@param data any
function Enemy:send(id, name, data) end

--- send on_event(name, data, from) to every other enemy of a kind, on their next turn
---@param kind string
---@param name string
---@param data any
function Enemy:send_kind(kind, name, data) end

--- take this enemy out of the game after its turn (no body, not drawn)
function Enemy:despawn() end

--- the hero is alive
---@return boolean
function game.hero_alive() end

--- the hero is rolling
---@return boolean
function game.hero_rolling() end

--- the hero is swinging
---@return boolean
function game.hero_attacking() end

--- the hero's feet x, y, z in metres
---@return number
---@return number
---@return number
function game.hero_position() end

--- spawn an enemy of a kind there (yaw in radians, as self:facing) after this tick: its id; or nil and why not (its kind.toml's spawn_slots bound how many are in the game at once, 4 spawns a tick, the point must be floor)
---@param kind string
---@param x number
---@param y number
---@param z number
---@param yaw? number
---@return integer
---@return string
function game.spawn(kind, x, y, z, yaw) end

--- what the hero does: free, roll, attack, hit (staggered), drink or dead
---@return string
function game.hero_state() end

--- the hero's hit points
---@return number
function game.hero_hp() end

--- an attack-token pool's tokens in use and its budget (0, 0 for an unknown pool)
---@param pool string
---@return integer
---@return integer
function game.tokens(pool) end

--- the seeded generator, as math.random (which it replaces)
---@param m? integer
---@param n? integer
---@return number
function game.random(m, n) end

--- write a line to the game's log
---@param message string
function game.log(message) end

---@class StateScript
---@field update fun(self: Enemy, dt: number) every tick while the state runs (required)
---@field enter? fun(self: Enemy) when the state starts (after the last state's exit)
---@field exit? fun(self: Enemy) when the state ends, before the next one's enter; its set_state is ignored
---@field on_hit? fun(self: Enemy, attacker: string, damage: number) a hit landed (before the engine's damage or death)
---@field on_animation_end? fun(self: Enemy, clip: string) the one-shot clip playing has reached its end
---@field on_event? fun(self: Enemy, name: string, data: any, from: integer) a timer ran out (data and from nil) or another enemy sent a message (from: its id)
---@field tags? string[] the state's tags: busy (hits do not stagger), invulnerable (hits do not land), or your own
---@field timeline? {[1]: number, [2]: fun(self: Enemy)}[] actions at seconds into the state, each once per entry: {{0.45, function(self) ... end}}
