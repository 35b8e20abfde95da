return {
  name = "corpus",
  source = "hostile-input corpus",
  w_min_mm = 0,
  w_max_mm = 70,
  band_mm = 10,
  fingers = (function() local t = {} for i = 1, 1000 do t[i] = { root_mm = { i, 0 }, pad = { across_mm = 1, thick_mm = 1 } } end return t end)(),
}
