-- Close in and choose a blow by distance: the sweep up close, the cleave a little further,
-- and now and then a running thrust from mid range. Each has its cooldown.
return {
  enter = function(self)
    self:play("walk", true)
  end,
  update = function(self, dt)
    local d = self:distance_to_hero()
    if not game.hero_alive() then
      self:play("idle", true)
      self:face_home(3)
    elseif d < 2.6 and self:cooldown_ready("sweep") then
      self:set_state("sweep")
    elseif d < 3.0 and self:cooldown_ready("cleave") then
      self:set_state("cleave")
    elseif d > 4.5 and d < 9 and self:cooldown_ready("thrust") and math.random() < 0.03 then
      self:set_state("thrust")
    elseif d > 2.2 then
      if d > 7 then
        self:play("run", true)
        self:move_to_hero(3.6, 1.8)
      else
        self:play("walk", true)
        self:move_to_hero(2.4, 1.8)
      end
    else
      self:play("walk", true)
      self:turn_toward_hero(4)
    end
  end,
}
