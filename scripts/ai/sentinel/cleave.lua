-- The overhead cleave (attacks.toml [cleave]): a long raise, aimed for 0.55 s. Its armour
-- ("busy") means hits do not stop it; a parry does.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("cleave")
  end,
  update = function(self, dt)
    if self:state_time() < 0.55 then
      self:turn_toward_hero(5)
    end
    if self:attack_done() then
      self:set_cooldown("cleave", 5)
      self:set_state("recover")
    end
  end,
}
