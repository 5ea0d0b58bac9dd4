-- Closes in and lunges when near.
return {
  enter = function(self)
    self:play("walk", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    if not game.hero_alive() then
      self:set_state("idle")
    elseif d < 2.4 and self:cooldown_ready("lunge") then
      self:set_state("strike")
    else
      self:move_toward_hero(self:setting("stalk_speed"))
    end
  end,
}
