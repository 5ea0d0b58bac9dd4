-- Walk back to the post (around what is in the way); turn to face the way it guards;
-- re-engage if it sees the hero come back.
return {
  enter = function(self)
    self:play("walk", true)
  end,
  update = function(self, dt)
    if game.hero_alive() and self:distance_to_hero() < 6 and self:can_see_hero() then
      self:set_state("move")
    elseif self:distance_to_home() < 0.4 then
      self:face_home(4)
      if self:state_time() > 0.5 then
        self:set_state("idle")
      end
    else
      self:move_home(2.4)
    end
  end,
}
