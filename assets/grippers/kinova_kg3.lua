-- kinova_kg3: Kinova KG-3 three-finger gripper (novel test gripper).
--
-- Mode: the only one. The thumb (finger 1) opposes fingers 2 and 3 (2-vs-1).
-- Layout (top-down, mm): S12 puts the finger bases on link_6 at thumb (2.8, 31.3) and
-- fingers 2/3 (±22.3, -27.1). Fingers 2/3 are yawed ≈±10.6 deg toward the thumb. The gripper
-- frame here is the S12 frame turned -90 deg and shifted 2.55 mm, x = y_S12 - 2.55, y = -x_S12,
-- so the thumb lies on +x and the origin is midway between the open tips (FK: y = +102.6 and
-- -97.5, S12).
-- Closing law: the fingers flex (two phalanges, 44 + ≈44 mm, 0-1.51 rad, S12). Seen from above,
-- each tip moves in its finger plane, so it is modelled as linear:
--   thumb: along -x from (+100, -2.8).
--   f2/f3: along their yawed planes, (cos 10.6, ∓sin 10.6), from (-100, ±35.5). The open-tip
--          lateral offset is 22.3 + (97.5 - 27.1)·tan(10.6 deg) = 35.5 (EST, from the S12 FK
--          and yaw). travel = 100 / cos(10.6 deg), so the x gap to the thumb closes exactly to 0.
--          At closed the contacts are at y = ±16.8. The pads' faces stay tilted 10.6 deg and
--          never cross the thumb's pad (checked: at y <= 8.45 the face is at x < 0).
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   bases, yaw 10.6, open tips y +102.6 / -97.5   S12 (kinova_finger_set.xacro, FK)
--   w 0-200            EST (S12 FK: 102.6 + 97.5 = 200.1 at open, tips meet near 1.1 rad)
--   pad 22.5 x 20      EST (S12 finger meshes, ≈22.5 across x 20 thick)
--   band 22            EST (≈ half of the ≈44 mm distal link, S12)

local W_MIN, W_MAX = 0, 200
local YAW = math.rad(10.6)
local OPEN_Y = 35.5              -- f2/f3 lateral offset at full open (EST, see above)
local TRAVEL = (W_MAX - W_MIN) / 2 / math.cos(YAW)  -- 101.7 along the yawed plane
local PAD = { across_mm = 22.5, thick_mm = 20 }

return {
  name = "kinova_kg3",
  source = "Thumb vs fingers 2/3. S12 kinova_finger_set.xacro: bases thumb (2.8, 31.3), f2/f3 "
    .. "(+-22.3, -27.1), f2/f3 yaw +-10.6 deg toward the thumb, open FK tips y +102.6 / -97.5 "
    .. "(frame turned so thumb is +x, origin midway). EST: w 0-200 (FK ≈200.1), f2/f3 open "
    .. "lateral 35.5 (from base + yaw), flexing tips modelled as linear, pad 22.5 x 20 (S12 "
    .. "meshes), band 22",
  description = "Kinova KG-3, thumb vs two yawed fingers, 0-200 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 22,
  fingers = {
    { name = "thumb", root_mm = { W_MAX / 2, -2.8 }, close_dir = { -1, 0 }, pad = PAD },
    {
      name = "f2",
      root_mm = { -W_MAX / 2, -OPEN_Y },
      close_dir = { math.cos(YAW), math.sin(YAW) },
      travel_mm = TRAVEL,
      pad = PAD,
    },
    {
      name = "f3",
      root_mm = { -W_MAX / 2, OPEN_Y },
      close_dir = { math.cos(YAW), -math.sin(YAW) },
      travel_mm = TRAVEL,
      pad = PAD,
    },
  },
}
