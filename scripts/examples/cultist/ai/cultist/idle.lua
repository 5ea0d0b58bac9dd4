-- Waits until the hero comes within sight, or another cultist calls for help.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    if game.hero_alive() and self:distance_to_hero() < self:setting("sight") then
      self:set_state("stalk")
    end
  end,
  on_event = function(self, name, data)
    if name == "help" then
      self:set_state("stalk")
    end
  end,
}
