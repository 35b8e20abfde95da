-- 3f-v2: xgrasp training gripper, one finger opposing two (our own design).
--
-- Layout (top-down, gripper frame, mm): a thumb A on +x opposes a pair B/C on -x at y = ±18.
-- W is the distance along x between A's contact face and the B/C contact points.
-- Closing laws (both are trained on):
--   A:   linear along -x (lead screw), 40 mm from x = +45 to x = +5.
--   B/C: rotary. Each rides on a 49 mm swing arm that turns about a pivot in the palm, at
--        (-25, ±63) (rotation axis = palm normal). The contact point moves on an arc from
--        (-45, ±18) at full open to (-5, ±18) at full closed, dipping to y = ±13.8 mid-stroke.
--        The sweep is 2*atan(20/45) = 47.9 deg (CCW for B at +y, CW for C at -y). The pad is
--        square to the arm, so it faces 24 deg away from +x at the ends of the stroke and
--        squarely at A mid-stroke.
-- Opening: at s = 1 the x gap is 45 - (-45) = 90 = w_max; at s = 0 it is 5 - (-5) = 10 = w_min.
--   At w_min the pads don't overlap: A's pad is x >= 5, B/C's pads are x <= -1.75, and B and C
--   stay 13 mm apart (|y| >= 6.6).
-- Mode: the only one (thumb against two fingers).
-- Sources: none; xgrasp design.

local W_MIN, W_MAX = 10, 90
local PAIR_Y = 18                      -- B/C contact point y at both ends of the stroke
local ARM_RISE = 45                    -- pivot height above the contact point (y)
local HALF_CHORD = (W_MAX - W_MIN) / 4 -- 20: each B/C contact moves 40 mm in x
local PIVOT_X = -(W_MAX + W_MIN) / 4   -- -25: midway between x = -45 and x = -5
local PIVOT_Y = PAIR_Y + ARM_RISE      -- 63
local SWEEP = 2 * math.deg(math.atan(HALF_CHORD / ARM_RISE))  -- 47.92 deg

local PAIR_PAD = { across_mm = 16, thick_mm = 10 }

return {
  name = "3f-v2",
  source = "xgrasp design: linear thumb (28 x 10 mm pad) opposing two fingers on 49 mm swing arms "
    .. "pivoting about the palm normal at (-25, +-63) mm, sweep +-47.9 deg; contact gap 10-90 mm; "
    .. "16 x 10 mm pair pads; 14 mm band; all numbers chosen, not measured",
  description = "training: thumb vs two rotary swing-arm fingers, 10-90 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 14,
  fingers = {
    {
      name = "A",
      root_mm = { W_MAX / 2, 0 },        -- (45, 0), default close_dir -x, travel 40
      pad = { across_mm = 28, thick_mm = 10 },
    },
    {
      name = "B",
      law = "rotary",
      root_mm = { -W_MAX / 2, PAIR_Y },  -- (-45, 18)
      pivot_mm = { PIVOT_X, PIVOT_Y },   -- (-25, 63)
      sweep_deg = SWEEP,                 -- +47.92: CCW swings the tip towards +x
      facing_deg = -SWEEP / 2,           -- -23.96: square to the arm at full open
      pad = PAIR_PAD,
    },
    {
      name = "C",
      law = "rotary",
      root_mm = { -W_MAX / 2, -PAIR_Y }, -- (-45, -18)
      pivot_mm = { PIVOT_X, -PIVOT_Y },  -- (-25, -63)
      sweep_deg = -SWEEP,                -- mirror of B
      facing_deg = SWEEP / 2,
      pad = PAIR_PAD,
    },
  },
}
