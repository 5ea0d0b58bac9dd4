-- Chase the hero along a path around pillars; swing when close and it is this soldier's turn
-- (an attack token: ai/tokens.toml), else circle at a distance until a token is free; give up
-- and go home when led too far away, or when the hero has been out of sight for 5 s.
return {
  enter = function(self)
    self:play("run", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    local unseen = self:unseen_for()
    if not game.hero_alive() or self:distance_to_home() > 14 or d > 13
        or (unseen > 5 and self:state_time() > 5) then
      self:set_state("back")
    elseif d < 3.5 and not self:has_token() and not (self:cooldown_ready("slash") and self:take_token()) then
      self:circle_hero(2.8, 1.8)
    elseif d < 1.9 and self:cooldown_ready("slash") then
      self:set_state("attack")
    elseif d > 1.5 then
      self:move_to_hero(3.2)
    else
      self:turn_toward_hero(6)
    end
  end,
}
