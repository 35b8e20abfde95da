-- made by xgrasp sweep from 2f-v1
return {
  band_mm = 10,
  description = "training: small parallel jaw, 0-70 mm, 20 mm pads",
  fingers = {
    {
      name = "right",
      pad = {
        across_mm = 35,
        thick_mm = 8,
      },
      root_mm = {
        35,
        0,
      },
    },
    {
      name = "left",
      pad = {
        across_mm = 35,
        thick_mm = 8,
      },
      root_mm = {
        -35,
        0,
      },
    },
  },
  name = "2f-v1-pad_across35",
  source = "xgrasp design: small parallel-jaw gripper, 0-70 mm stroke (35 mm per jaw), 20 mm wide x 8 mm thick pads, 10 mm fingertip band; all numbers chosen, not measured; xgrasp sweep: pad_across35",
  w_max_mm = 70,
  w_min_mm = 0,
}
