-- The second phase's stamp (attacks.toml [slam]): a shock wave all around it, wider than the
-- leap's landing. A ring on the floor shows its reach while it winds up; only a roll out of
-- it (or through it at the right moment) escapes.
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("slam")
  end,
  update = function(self, dt)
    if self:attack_done() then
      self:set_cooldown("slam", 6)
      self:set_state("idle")
    end
  end,
}
