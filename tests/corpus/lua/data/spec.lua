-- 2f-v1: xgrasp training gripper, parallel jaw (our own design).
--
-- Layout (top-down, gripper frame, mm): two jaws opposed along x, contact faces at x = ±w/2.
-- Closing law: linear, both jaws symmetric (default close_dir = towards the origin and default
-- travel = (w_max - w_min)/2 per jaw), so the contact faces are exactly W(j) apart.
-- Mode: the only one (pinch / parallel grasp).
-- Sources: none; xgrasp design. A small jaw: 0-70 mm opening, 20 x 8 mm pads, 10 mm fingertip band.

return {
  name = "outside-spec",
  source = "xgrasp design: small parallel-jaw gripper, 0-70 mm stroke (35 mm per jaw), "
    .. "20 mm wide x 8 mm thick pads, 10 mm fingertip band; all numbers chosen, not measured",
  description = "training: small parallel jaw, 0-70 mm, 20 mm pads",
  w_min_mm = 0,
  w_max_mm = 70,
  band_mm = 10,
  fingers = {
    { name = "right", root_mm = { 35, 0 }, pad = { across_mm = 20, thick_mm = 8 } },
    { name = "left", root_mm = { -35, 0 }, pad = { across_mm = 20, thick_mm = 8 } },
  },
}
