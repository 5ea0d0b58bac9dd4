-- The entrance: the Gate Warden roars as the arena gate falls, and two soldiers answer.
local summon = function(self)
  local x, y, z = self:position()
  for _, side in ipairs({ -1, 1 }) do
    local id, why = game.spawn("soldier", x + 4 * side, y, z + 3, 0)
    if not id then
      game.log("no reinforcement: " .. why)
    end
  end
end

return {
  enter = function(self)
    self:play("scream", false)
    self:sound("boss_roar")
    self:shake(0.35)
    summon(self)
  end,
  update = function(self, dt)
    self:turn_toward_hero(2)
    if self:animation_done() then
      self:set_state("idle")
    end
  end,
}
