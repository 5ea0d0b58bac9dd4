-- Stalk the hero (around the pillars); swipe when close, leap from mid range, roar now and then.
return {
  enter = function(self)
    self:play("walk", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    if not game.hero_alive() then
      self:set_state("idle")
    elseif d < 3.8 and self:cooldown_ready("swipe") then
      self:set_state("swipe_attack")
    elseif d >= 6 and d < 16 and self:cooldown_ready("jump") and math.random() < 0.02 then
      self:set_state("jump_attack")
    elseif self:state_time() > 3 and self:cooldown_ready("scream") and math.random() < 0.004 then
      self:set_state("scream")
    elseif d > 3 then
      if d > 10 then
        self:play("run", true)
        self:move_to_hero(4.6, 2.5)
      else
        self:play("walk", true)
        self:move_to_hero(3.0, 2.5)
      end
    else
      self:turn_toward_hero(4)
    end
  end,
}
