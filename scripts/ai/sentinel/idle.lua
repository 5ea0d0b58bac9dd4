-- The sentinel stands guard before the stairs to the arena. It wakes when it sees the hero
-- within 12 m, with a shout that shakes the corridor.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    if game.hero_alive() and self:distance_to_hero() < 12 and self:can_see_hero() then
      self:sound("sentinel_roar")
      self:shake(0.2)
      self:set_state("move")
    end
  end,
}
