return {
  name = "corpus",
  source = "hostile-input corpus",
  w_min_mm = 0,
  w_max_mm = 70,
  band_mm = 10,
  fingers = { { root_mm = { 35 }, pad = { across_mm = 20, thick_mm = 8 } }, { root_mm = { -35, 0 }, pad = { across_mm = 20, thick_mm = 8 } } },
}
