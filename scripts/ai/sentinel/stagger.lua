-- Parried: the engine sends it here. It reels for the whole clip, open to the hero.
return {
  enter = function(self)
    self:play("stagger", false)
  end,
  update = function(self, dt)
    if self:animation_done() then
      self:set_state("move")
    end
  end,
}
