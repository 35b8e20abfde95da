-- 4f-v1: xgrasp training gripper, two opposed pairs (our own design).
--
-- Layout (top-down, gripper frame, mm): two fingers on +x at y = ±24 oppose two on -x at y = ±24.
-- It is a wide parallel jaw with split jaws. W is the x distance between the two contact lines.
-- Closing law: linear along ±x (explicit close_dir, so the off-axis fingers travel parallel to x,
-- not towards the origin); default travel (160 - 16)/2 = 72 mm per finger.
-- Pads: 30 mm across, 14 mm thick, so each jaw has a 18 mm slot between its fingers.
-- Mode: the only one (four-point parallel grasp).
-- Sources: none; xgrasp design.

local W_MIN, W_MAX = 16, 160
local PAIR_Y = 24
local PAD = { across_mm = 30, thick_mm = 14 }

return {
  name = "4f-v1",
  source = "xgrasp design: large split parallel jaw, two fingers per jaw at y = +-24 mm, "
    .. "16-160 mm gap (72 mm per jaw), 30 x 14 mm pads, 18 mm band; all numbers chosen, not measured",
  description = "training: two opposed finger pairs, linear, 16-160 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 18,
  fingers = {
    { name = "r1", root_mm = { W_MAX / 2, PAIR_Y }, close_dir = { -1, 0 }, pad = PAD },
    { name = "r2", root_mm = { W_MAX / 2, -PAIR_Y }, close_dir = { -1, 0 }, pad = PAD },
    { name = "l1", root_mm = { -W_MAX / 2, PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
    { name = "l2", root_mm = { -W_MAX / 2, -PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
  },
}
