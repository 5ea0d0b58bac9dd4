-- A wide claw swipe in front of it.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("swipe")
  end,
  update = function(self, dt)
    if self:state_time() < 0.4 then
      self:turn_toward_hero(3)
    end
    if self:attack_done() then
      self:set_cooldown("swipe", 1.4)
      self:set_state("idle")
    end
  end,
}
