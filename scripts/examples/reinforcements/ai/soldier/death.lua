-- Fallen. After six seconds the body is carried off (despawned), which frees a spawn slot.
return {
  enter = function(self)
    self:play("death", false)
    self:sound("death")
    self:start_timer("carried_off", 6)
  end,
  update = function(self, dt) end,
  on_event = function(self, name)
    if name == "carried_off" then
      self:despawn()
    end
  end,
}
