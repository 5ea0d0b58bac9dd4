-- The leap: crouch and aim, fly to where the hero stood, land hitting all around and shaking
-- the ground (the engine shakes the camera on landing, and marks the landing spot while it
-- flies). More often in the second phase.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("jump")
  end,
  update = function(self, dt)
    local t = self:state_time()
    if t < 0.35 then
      self:turn_toward_hero(6)
    elseif t < 0.4 then
      self:leap_to_hero(0.93, 2.6)
    end
    if self:attack_done() then
      self:set_cooldown("jump", self:memory().phase == 2 and 5 or 7)
      self:set_state("idle")
    end
  end,
}
