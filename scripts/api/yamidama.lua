---@meta
-- YAMIDAMA's state-script API, for editors with the Lua language server (LuaLS).
-- Generated from src/script/api.rs: `yamidama check-scripts --stubs > scripts/api/yamidama.lua`.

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

--- move towards the spawn point this tick at speed m/s
---@param speed number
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

--- start the named attack of the kind's attacks.toml (slash, swipe, jump): clip, speed, hit box, damage
---@param name string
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
---@field on_event? fun(self: Enemy, name: string, data: any) a timer ran out (data nil) or another enemy broadcast
---@field tags? string[] the state's tags: busy (hits do not stagger), invulnerable (hits do not land), or your own
---@field timeline? {[1]: number, [2]: fun(self: Enemy)}[] actions at seconds into the state, each once per entry: {{0.45, function(self) ... end}}
