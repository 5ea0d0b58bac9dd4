-- Staggered by a hit: wait for the flinch to play out, then fight on.
return {
  enter = function(self)
    self:play("hit", false)
  end,
  update = function(self, dt)
    if self:animation_done() then
      self:set_state("move")
    end
  end,
}
