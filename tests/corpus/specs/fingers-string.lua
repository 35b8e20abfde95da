return {
  name = "corpus",
  source = "hostile-input corpus",
  w_min_mm = 0,
  w_max_mm = 70,
  band_mm = 10,
  fingers = "two",
}
