-- Fallen. The engine stops hit boxes and collisions; the body stays.
return {
  enter = function(self)
    self:play("death", false)
    self:sound("death")
  end,
  update = function(self, dt) end,
}
