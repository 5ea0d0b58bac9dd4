-- The soldier stands guard until it sees the hero within 9 m (walls and closed gates hide
-- the hero) or hears a comrade's shout; then it shouts itself (passing the alarm on) and
-- gives chase.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    if game.hero_alive() and self:distance_to_hero() < 9 and self:can_see_hero() then
      self:broadcast("alert", nil, 10)
      self:set_state("move")
    end
  end,
  on_event = function(self, name, data, from)
    if name == "alert" then
      -- Pass the shout on: a hall full of guards wakes one after another.
      self:broadcast("alert", nil, 10)
      self:set_state("move")
    end
  end,
}
