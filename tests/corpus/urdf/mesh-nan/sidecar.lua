return {
  name = "corpus-urdf",
  source = "hostile-input corpus",
  urdf = "model.urdf",
  joints = { jl = { open = 0.03, closed = 0.005 } },
  approach = { 0, 0, 1 },
  closing_axis = { 1, 0, 0 },
  w_min_mm = 10,
  w_max_mm = 60,
  band_mm = 10,
}
