-- A roar that shakes the arena and calls two more soldiers, while slots are free.
return {
  enter = function(self)
    self:play("scream", false)
    self:sound("boss_roar")
    self:shake(0.35)
    local x, y, z = self:position()
    for _, side in ipairs({ -1, 1 }) do
      game.spawn("soldier", x + 4 * side, y, z + 3, 0)
    end
  end,
  update = function(self, dt)
    if self:animation_done() then
      self:set_cooldown("scream", 12)
      self:set_state("move")
    end
  end,
}
