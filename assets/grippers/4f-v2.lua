-- 4f-v2: xgrasp training gripper, four fingers at 90 deg closing radially (our own design).
--
-- Layout (top-down, gripper frame, mm): contact points on a circle, fingers at 0, 90, 180, 270 deg.
-- W is the diameter of the circle through the contact points: r = W/2.
-- Closing law: linear and radial (default close_dir = towards the origin, default travel =
-- (w_max - w_min)/2 = 38 mm per finger).
-- Pads: narrow 12 mm x 10 mm tips. At w_min = 24 (r = 12) a pad's front corner is at
-- atan(6/12) = 26.6 deg < 45 deg, so neighbouring pads stay apart.
-- Mode: the only one (centric four-point grasp).
-- Sources: none; xgrasp design.

local W_MIN, W_MAX = 24, 100
local R = W_MAX / 2
local PAD = { across_mm = 12, thick_mm = 10 }

return {
  name = "4f-v2",
  source = "xgrasp design: four-jaw radial gripper, fingers at 0/90/180/270 deg, contact circle "
    .. "diameter 24-100 mm (38 mm radial stroke per finger), 12 x 10 mm pads, 12 mm band; "
    .. "all numbers chosen, not measured",
  description = "training: 4 fingers at 90 deg, radial linear closing, 24-100 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 12,
  fingers = {
    { name = "f1", root_mm = { R, 0 }, pad = PAD },
    { name = "f2", root_mm = { 0, R }, pad = PAD },
    { name = "f3", root_mm = { -R, 0 }, pad = PAD },
    { name = "f4", root_mm = { 0, -R }, pad = PAD },
  },
}
