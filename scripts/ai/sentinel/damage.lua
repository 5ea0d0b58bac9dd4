-- Its poise broken by the hero's blows: a flinch, then back to the fight.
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
