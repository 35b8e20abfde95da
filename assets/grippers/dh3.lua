-- dh3: DH Robotics DH-3 three-finger gripper (novel test gripper).
--
-- Mode: two parallel fingers against one. Fingers 1 and 3 are turned about the palm normal so
-- they face finger 2 (S15: finger 1 -1..0.54 rad, finger 3 follows). That is a preset of the
-- mode, not a motion during closing, so it is static here. It is modelled as exactly parallel,
-- a 60 deg turn from the radial pose; the S15 limit of -57 deg would leave them 3 deg off parallel.
-- Layout (S15 palm frame, mm): finger bases on r = 32.3. Finger 2 is at 0 deg, fingers 1/3 at
-- ±120 deg, i.e. at (-16.15, ±27.97).
-- Closing law: each finger is a parallelogram (55 mm link, 0-1.16 rad, S15), so the pad keeps
-- its orientation. Seen from above, it translates along the finger plane: linear. The FK tip
-- joint runs from 68 to 12 mm from the palm centre, measured along the finger (S15 FK, EST). The
-- contact face is ≈7 mm inboard of it (EST), so relative to a finger base the contact goes from
-- +28.7 to -27.3 mm, a 56 mm stroke.
--   finger 2 contact (palm frame): x = 61 (open) -> 5 (closed)
--   fingers 1/3 contact: x = -16.15 - 35.7 + 7 = -44.85 (open) -> +11.15 (closed), y = ±27.97
-- The strokes are equal, so the grasp centre is fixed at palm x = (61 - 44.85)/2 = 8.08. The
-- gripper frame's origin is put there (palm centre at gripper (-8.08, 0)). The open gap is
-- 61 + 44.85 = 105.85, so w_max = 106 (rounded) and each finger travels 53 mm (< 56 available).
-- w_min 0: the pair's pads (|y| >= 14.97) straddle finger 2's pad (|y| <= 13), so the fingers
-- can close past each other without interpenetrating.
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   r 32.3, finger angles 0/±120, finger-1 rotation range, parallelogram   S15 (dh3_urdf.urdf)
--   tip 68 -> 12 mm, pad 7 mm inboard, w 0-106 in this mode               EST (S15 FK); the
--                                                                          radial mode would be ≈9-122 (EST)
--   pad 26 x 28        EST (S15 tip mesh bbox 28 x 27 x 53; ≈25-27 across, 28 thick)
--   band 25            EST (the tip mesh is 53 long, S15; capped at 25)

local W_MIN, W_MAX = 0, 106
local PAIR_Y = 32.3 * math.sin(math.rad(120))   -- 27.97
local PAD = { across_mm = 26, thick_mm = 28 }

return {
  name = "dh3",
  source = "2-parallel-vs-1 mode (fingers 1/3 turned 60 deg to face finger 2; S15 rotation range "
    .. "-57..+31 deg, modelled parallel). S15 dh3_urdf.urdf: bases r 32.3 at 0/+-120 deg, "
    .. "parallelogram fingers. EST: FK tip 68 -> 12 mm, contact 7 mm inboard -> 56 mm stroke, "
    .. "grasp centre 8.08 mm ahead of the palm centre, w 0-106 (105.85), pad 26 x 28 (S15 tip "
    .. "mesh bbox), band 25 (53 mm tip, capped)",
  description = "DH Robotics DH-3, two parallel fingers vs one, 0-106 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 25,
  fingers = {
    { name = "f2", root_mm = { W_MAX / 2, 0 }, close_dir = { -1, 0 }, pad = PAD },
    { name = "f1", root_mm = { -W_MAX / 2, PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
    { name = "f3", root_mm = { -W_MAX / 2, -PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
  },
}
