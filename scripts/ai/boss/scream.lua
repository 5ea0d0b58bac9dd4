-- A roar that shakes the hall (and gives the hero a moment); at half health, move.lua sends
-- the boss here to roar into its second phase.
return {
  enter = function(self)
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
