-- The soldier stands guard until the hero comes within 9 m.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    if game.hero_alive() and self:distance_to_hero() < 9 then
      self:set_state("move")
    end
  end,
}
