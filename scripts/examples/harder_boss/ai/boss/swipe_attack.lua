-- The harder boss: swipes again after 0.6 s instead of 1.4 s.
return {
  enter = function(self)
    self:attack("swipe")
  end,
  update = function(self, dt)
    if self:state_time() < 0.4 then
      self:turn_toward_hero(3)
    end
    if self:attack_done() then
      self:set_cooldown("swipe", 0.6)
      self:set_state("idle")
    end
  end,
}
