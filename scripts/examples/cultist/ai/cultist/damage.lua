-- Hurt: calls the cultists within 15 m to the fight, and goes back at the hero when the hit
-- reaction has played.
return {
  enter = function(self)
    self:play("hit", false)
    self:broadcast("help", self:hp(), 15)
  end,
  update = function(self, dt) end,
  on_animation_end = function(self, clip)
    self:set_state("stalk")
  end,
}
