-- wsg50: Weiss WSG 50 parallel gripper (novel test gripper).
--
-- Layout (top-down, gripper frame, mm): two fingers opposed along x, contact faces at ±w/2.
-- Closing law: linear (prismatic jaws), default close_dir and travel, so the faces are W apart.
-- Mode: the only one (parallel grasp).
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   w 0-110 mm      S1 (Drake SDF: prismatic limits 0..±0.055 m per finger) and
--                   S2 (WSG 50 manual fw 4.0 §7.2: 55 mm stroke per finger).
--   pad 20 x 16 mm  S1 (Drake finger box 16 x 75 x 20 mm): 20 across, 16 thick.
--   band 20 mm      EST: the fingertip band, taken equal to the finger width (the finger is
--                   75 mm long, S1; not all of it shows in the tip band).
-- Not used: the WSG-FMF finger (30 -> ~22 x 23, EST, S2) and its ≈6 mm minimum (S22).

return {
  name = "wsg50",
  source = "S1 Drake schunk_wsg_50.sdf (prismatic 0..55 mm per finger -> w 0-110; finger box "
    .. "16 x 75 x 20 mm -> pad 20 across x 16 thick), S2 WSG 50 manual §7.2 (55 mm stroke per "
    .. "finger); band 20 EST (= finger width)",
  description = "Weiss WSG 50, parallel jaw, 0-110 mm (Drake finger)",
  w_min_mm = 0,
  w_max_mm = 110,
  band_mm = 20,
  fingers = {
    { name = "right", root_mm = { 55, 0 }, pad = { across_mm = 20, thick_mm = 16 } },
    { name = "left", root_mm = { -55, 0 }, pad = { across_mm = 20, thick_mm = 16 } },
  },
}
