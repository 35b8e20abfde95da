-- robotiq_3f: Robotiq 3-Finger Adaptive Gripper (novel test gripper).
--
-- Mode: Basic (S8). Fingers B and C stand roughly parallel, side by side, and oppose finger A.
-- The scissor joint is at 0, so no palm-plane rotation is modelled. The S7 ±11 deg scissor only
-- matters for the Wide / Pinch / Scissor modes.
-- Layout (top-down, gripper frame = S6 palm frame seen from above, mm): A at y = 0 on +x, B/C at
-- y = ±36 on -x (S6 roots A (+45.5, 0), B/C (-45.5, ±36)). W is the x gap between A's contact
-- and the B/C contacts.
-- Closing law: the fingers flex (three underactuated phalanges, S6). Seen from above, the
-- fingertip contact moves along the A <-> B/C axis, so it is modelled as linear along ±x, with
-- the root at the full-open contact point. travel = (w_max - w_min)/2 per finger.
-- B/C pads span |y| = 20.65..51.35 and A's spans |y| <= 15.35, so A closes between B and C
-- (the fingers interlace in Basic mode). w_min = 0 needs no interpenetration.
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   w_max 155 mm    EST: datasheet value recalled, not sourced. It is consistent with S6 FK:
--                   at open the tip axis is at x = ±93, so the contact face is 15.5 mm inboard.
--   w_min 0 mm      EST (gripper-specs.md summary "≈0-155").
--   B/C y = ±36     S6 (B/C roots at palm z = ±36 mm); A at y = 0, S6.
--   pad across 30.7 S6 (links ≈30.7 mm wide).
--   pad thick 31    EST: 2 x 15.5, i.e. the contact face 15.5 mm inboard of the S6 FK tip axis,
--                   taken as the middle of the phalanx. The phalanx depth itself is not in the sources.
--   band 25 mm      EST: the distal phalanx is ≈38 mm long (S6); capped at 25.

local W_MIN, W_MAX = 0, 155
local BC_Y = 36
local PAD = { across_mm = 30.7, thick_mm = 31 }

return {
  name = "robotiq_3f",
  source = "Basic mode, A opposing B+C (S8 modes). Layout S6 xacro: A (+45.5, 0), B/C (-45.5, +-36) "
    .. "-> contacts A (+77.5, 0), B/C (-77.5, +-36); phalanx width 30.7 (S6) = pad across. EST: "
    .. "w_max 155 (recalled datasheet; fits S6 FK tip axis +-93 at open), w_min 0, pad thick 31 "
    .. "(2 x (93 - 77.5)), band 25 (distal ≈38 long S6, capped). Flexing fingers modelled as "
    .. "linear contacts along x; scissor (S7 +-11 deg) at 0",
  description = "Robotiq 3F, Basic mode (A vs B+C), 0-155 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 25,
  fingers = {
    { name = "A", root_mm = { W_MAX / 2, 0 }, close_dir = { -1, 0 }, pad = PAD },
    { name = "B", root_mm = { -W_MAX / 2, BC_Y }, close_dir = { 1, 0 }, pad = PAD },
    { name = "C", root_mm = { -W_MAX / 2, -BC_Y }, close_dir = { 1, 0 }, pad = PAD },
  },
}
