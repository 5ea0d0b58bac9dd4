-- A short pause between moves, facing the hero.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    self:turn_toward_hero(3)
    if self:state_time() > 0.6 and game.hero_alive() then
      self:set_state("move")
    end
  end,
}
