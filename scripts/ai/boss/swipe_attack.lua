-- A wide claw swipe in front of it (attacks.toml [swipe]; [swipe_fast] in the second phase).
-- The shield cannot stop it: the game marks where it lands while it winds up.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    if self:memory().phase == 2 then
      self:attack("swipe_fast")
    else
      self:attack("swipe")
    end
  end,
  update = function(self, dt)
    if self:state_time() < 0.4 then
      self:turn_toward_hero(3)
    end
    if self:attack_done() then
      self:set_cooldown("swipe", self:memory().phase == 2 and 1.0 or 1.4)
      self:set_state("idle")
    end
  end,
}
