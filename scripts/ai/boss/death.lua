-- The Gate Warden falls: the game declares victory once the fall has played.
return {
  enter = function(self)
    self:play("death", false)
    self:sound("boss_roar")
  end,
  update = function(self, dt) end,
}
