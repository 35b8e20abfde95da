-- franka: Franka Emika Hand (novel test gripper).
--
-- Layout (top-down, gripper frame, mm): two fingers opposed along x, contact faces at ±w/2.
-- Closing law: linear (prismatic), default close_dir and travel, so the faces are W apart.
-- Mode: the only one (parallel grasp).
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   w 0-80 mm           S3 (franka_hand.xacro: prismatic joints 0-0.04 m each).
--   pad 17.5 x 15.2 mm  S3 (fingertip collision block 17.5 x 15.2 x 18.5 mm):
--                       17.5 across, 15.2 thick.
--   band 18.5 mm        S3 (the same tip block is 18.5 mm long along the approach axis).
-- Not used: the rubber pad 18 x 3 x 15 mm (S3), which sits on the tip block.

return {
  name = "franka",
  source = "S3 franka_hand.xacro (prismatic 0-40 mm per finger -> w 0-80; fingertip collision "
    .. "block 17.5 x 15.2 x 18.5 mm -> pad 17.5 across x 15.2 thick, band 18.5)",
  description = "Franka Emika Hand, parallel jaw, 0-80 mm",
  w_min_mm = 0,
  w_max_mm = 80,
  band_mm = 18.5,
  fingers = {
    { name = "right", root_mm = { 40, 0 }, pad = { across_mm = 17.5, thick_mm = 15.2 } },
    { name = "left", root_mm = { -40, 0 }, pad = { across_mm = 17.5, thick_mm = 15.2 } },
  },
}
