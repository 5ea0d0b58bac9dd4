-- Half a second to bring the greatsword back: the opening after every blow.
return {
  enter = function(self)
    self:play("idle", true)
  end,
  update = function(self, dt)
    if self:state_time() > 0.5 then
      self:set_state("move")
    end
  end,
}
