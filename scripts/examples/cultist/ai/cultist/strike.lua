-- One lunge. `busy`: a hit does not interrupt it. self:memory() counts the strikes; it is this
-- cultist's own (a global here would be shared by every cultist).
return {
  tags = { "attack", "busy" },
  enter = function(self)
    self:attack("lunge")
  end,
  timeline = {
    { 0.1, function(self) self:turn_toward_hero(20) end },
  },
  update = function(self, dt)
    if self:attack_done() then
      local memory = self:memory()
      memory.strikes = (memory.strikes or 0) + 1
      self:set_cooldown("lunge", 0.8)
      if memory.strikes >= self:setting("strikes_before_retreat") then
        self:set_state("retreat")
      else
        self:set_state("stalk")
      end
    end
  end,
}
