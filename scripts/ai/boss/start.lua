-- The entrance: the Gate Warden roars as the arena gate falls.
return {
  enter = function(self)
    self:play("scream", false)
    self:sound("boss_roar")
    self:shake(0.35)
  end,
  update = function(self, dt)
    self:turn_toward_hero(2)
    if self:animation_done() then
      self:set_state("idle")
    end
  end,
}
