-- A roar that shakes the hall (and gives the hero a moment). The first roar at half health
-- begins the second phase.
return {
  enter = function(self)
    if self:memory().phase ~= 2 and self:hp() <= self:max_hp() * 0.5 then
      self:memory().phase = 2
    end
    self:play("scream", false)
    self:sound("boss_roar")
    self:shake(0.35)
  end,
  update = function(self, dt)
    if self:animation_done() then
      self:set_cooldown("scream", 12)
      self:set_state("move")
    end
  end,
}
