-- Stalk the hero (around the pillars); swipe when close, leap from mid range, roar now and
-- then. It reads the hero: a potion drunk in its reach is answered at once (a swipe close by,
-- a leap from further), and a roll close by with a swipe whose claw arrives after the roll's
-- safe moment. At half health it roars into its second phase: faster, quicker swipes, more
-- leaps, and a stamp whose shock wave reaches further than the leap's landing.
local function punish(self, d)
  if not game.hero_alive() or not self:cooldown_ready("punish") then
    return nil
  end
  local hero = game.hero_state()
  local next = nil
  if hero == "drink" and d < 4 then
    next = "swipe_attack"
  elseif hero == "drink" and d < 16 then
    next = "jump_attack"
  elseif hero == "roll" and d < 6 and self:cooldown_ready("swipe") then
    next = "swipe_attack"
  end
  if next then
    self:set_cooldown("punish", 3)
  end
  return next
end

return {
  enter = function(self)
    self:play("walk", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    local rage = self:memory().phase == 2
    local answer = nil
    if game.hero_alive() and not rage and self:hp() <= self:max_hp() * 0.5 then
      -- The second phase begins with this roar (kept in memory, so a mod's own scream
      -- works as the roar too).
      self:memory().phase = 2
      self:set_state("scream")
      return
    end
    if game.hero_alive() then
      answer = punish(self, d)
    end
    if not game.hero_alive() then
      self:set_state("idle")
    elseif answer then
      self:set_state(answer)
    elseif rage and d < 5 and self:cooldown_ready("slam") then
      self:set_state("slam_attack")
    elseif d < 3.8 and self:cooldown_ready("swipe") then
      self:set_state("swipe_attack")
    elseif d >= 6 and d < 16 and self:cooldown_ready("jump") and math.random() < 0.02 then
      self:set_state("jump_attack")
    elseif self:state_time() > 3 and self:cooldown_ready("scream") and math.random() < 0.004 then
      self:set_state("scream")
    elseif d > 3 then
      if d > 10 then
        self:play("run", true)
        self:move_to_hero(rage and 5.5 or 4.6, 2.5)
      else
        self:play("walk", true)
        self:move_to_hero(rage and 3.6 or 3.0, 2.5)
      end
    else
      self:turn_toward_hero(4)
    end
  end,
}
