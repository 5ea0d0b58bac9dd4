-- Chase the hero; swing when close; give up and go home when led too far away.
return {
  enter = function(self)
    self:play("run", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    if not game.hero_alive() or self:distance_to_home() > 14 or d > 13 then
      self:set_state("back")
    elseif d < 1.9 and self:cooldown_ready("slash") then
      self:set_state("attack")
    elseif d > 1.5 then
      self:move_toward_hero(3.2)
    else
      self:turn_toward_hero(6)
    end
  end,
}
