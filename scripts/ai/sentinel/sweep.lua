-- A horizontal sweep (attacks.toml [sweep]): aim during the first 0.35 s, then commit.
return {
  tags = { "attack" },
  enter = function(self)
    self:attack("sweep")
  end,
  update = function(self, dt)
    if self:state_time() < 0.35 then
      self:turn_toward_hero(5)
    end
    if self:attack_done() then
      self:set_cooldown("sweep", 2.2)
      self:set_state("recover")
    end
  end,
}
