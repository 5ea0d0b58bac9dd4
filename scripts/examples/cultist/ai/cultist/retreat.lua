-- Backs off for a second and a half, then comes again (a timer's event ends it).
return {
  enter = function(self)
    self:memory().strikes = 0
    self:play("walk", true)
    self:start_timer("regroup", 1.5)
  end,
  update = function(self, dt)
    self:move_away_from_hero(2.0)
  end,
  on_event = function(self, name, data)
    if name == "regroup" then
      self:set_state("stalk")
    end
  end,
}
