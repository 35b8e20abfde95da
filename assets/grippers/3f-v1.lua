-- 3f-v1: xgrasp training gripper, three fingers at 120 deg closing radially (our own design).
--
-- Layout (top-down, gripper frame, mm): contact points on a circle, fingers at 0, 120 and 240 deg.
-- W is the diameter of the circle through the three contact points: r = W/2.
-- Closing law: linear and radial (default close_dir = towards the origin, default travel =
-- (w_max - w_min)/2 = 60 mm per finger), like a three-jaw chuck.
-- Mode: the only one (centric radial grasp).
-- Pads: a tapered fingertip, 14 mm across at the contact face and 22 mm at the back, 12 mm thick
-- (a polygon, finger frame, x <= 0). At w_min = 20 (r = 10) the pads stay inside their own
-- 120 deg sectors (the front corner is at atan(7/10) = 35 deg < 60 deg), so they never overlap.
-- Sources: none; xgrasp design.

local W_MIN, W_MAX = 20, 140

-- Full-open contact point of a finger at angle `deg` (counter-clockwise from +x).
local function at_open(deg)
  local r = W_MAX / 2
  return { r * math.cos(math.rad(deg)), r * math.sin(math.rad(deg)) }
end

-- Tapered tip: front face 14 mm, back 22 mm, 12 mm deep (counter-clockwise).
local TAPER = { { -12, -11 }, { 0, -7 }, { 0, 7 }, { -12, 11 } }

return {
  name = "3f-v1",
  source = "xgrasp design: three-jaw radial gripper, fingers at 0/120/240 deg, contact circle "
    .. "diameter 20-140 mm (60 mm radial stroke per finger), tapered 14-22 mm x 12 mm pads, "
    .. "15 mm band; all numbers chosen, not measured",
  description = "training: 3 fingers at 120 deg, radial linear closing, 20-140 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 15,
  fingers = {
    { name = "f1", root_mm = at_open(0), pad_polygon_mm = TAPER },    -- (70, 0)
    { name = "f2", root_mm = at_open(120), pad_polygon_mm = TAPER },  -- (-35, 60.6)
    { name = "f3", root_mm = at_open(240), pad_polygon_mm = TAPER },  -- (-35, -60.6)
  },
}
