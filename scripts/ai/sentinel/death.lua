-- Down. The arena's gate opens (the engine sees every gatekeeper fallen).
return {
  enter = function(self)
    self:play("death", false)
    self:sound("death")
  end,
  update = function(self, dt) end,
}
