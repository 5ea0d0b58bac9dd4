return {
  enter = function(self)
    self:play("death", false)
    self:sound("death")
  end,
  update = function(self, dt) end,
}
