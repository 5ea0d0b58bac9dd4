-- The running thrust (attacks.toml [thrust]: a lunge of 5.5 m/s until the point lands),
-- aimed for 0.4 s; armoured like the cleave.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("thrust")
  end,
  update = function(self, dt)
    if self:state_time() < 0.4 then
      self:turn_toward_hero(5)
    end
    if self:attack_done() then
      self:set_cooldown("thrust", 6)
      self:set_state("recover")
    end
  end,
}
