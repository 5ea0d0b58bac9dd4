-- One slash (its hit window and damage come from the game's attack data).
return {
  tags = { "attack" },
  enter = function(self)
    self:attack("slash")
  end,
  update = function(self, dt)
    if self:state_time() < 0.3 then
      self:turn_toward_hero(5)
    end
    if self:attack_done() then
      self:set_cooldown("slash", 1.0)
      self:set_state("attack_break")
    end
  end,
}
