-- The opening after a swing: the soldier gives its turn to the next (its attack token) and
-- catches its breath for half a second to a second.
return {
  enter = function(self)
    self:play("idle", true)
    self:release_token()
    self:set_cooldown("break", 0.5 + 0.5 * math.random())
  end,
  update = function(self, dt)
    if self:cooldown_ready("break") then
      self:set_state("move")
    end
  end,
}
