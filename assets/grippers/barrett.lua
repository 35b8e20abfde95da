-- barrett: Barrett BH8-282 hand (novel test gripper).
--
-- Mode: spread = 0 (S11). F1 and F2 sit side by side and oppose the fixed F3 (a 2-vs-1 grasp).
-- The spread joint stays at 0, so no palm-plane rotation is modelled.
-- Layout (top-down, mm): S9 places the F1/F2 spread axes at (±25, 0) with the flexion axes
-- A1 = 50 out (at spread 0: (±25, +50)), and F3 at (0.8, -50). The gripper frame here is the S9
-- palm frame turned +90 deg, (x, y) -> (-y, x), so the F3 <-> F1/F2 axis is gripper x:
-- F3 at y = +0.8 on +x, F1/F2 at y = ±25 on -x. The origin is the palm centre.
-- Closing law: the fingers flex (A2 = 70, distal ≈55, distal coupled θ/3 + 42.46 deg; S9, S10).
-- Seen from above, the tip moves radially: r(θ) = 50 + 70 cos(θ - 2.5) + 55 cos(θ - 2.5 + θ/3 + 42.5),
-- ≈162 mm at θ = 0 and ≈0 at θ ≈ 90 deg (EST). So it is modelled as linear along ±x with the
-- root at the full-open contact point.
-- w_max: the theoretical opposed opening is ≈320 mm (2 x 162, EST). It is capped at a practical
-- 200 mm working range (EST, as gripper-specs.md advises), so the contacts start at r = 100.
-- w_min 0: r reaches ≈0 (EST). F3's pad (|y - 0.8| <= 11.5) passes between F1/F2's pads
-- (|y| >= 13.5), so the fingers interlace without overlapping.
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   F1/F2 y = ±25, F3 y = 0.8   S9 (GraspIt BH8-280 model; the 282 has the same kinematics, S11)
--   w 0-200                     EST (r(θ) from S9/S10 link lengths; 200 cap, EST)
--   pad 23 x 20.5               S9 (link3.iv distal mesh section 23 x 20.5 mm)
--   band 23                     EST (≈ distal width; the distal is ≈55-59 mm long, S9/S10)

local W_MIN, W_MAX = 0, 200
local PAD = { across_mm = 23, thick_mm = 20.5 }

return {
  name = "barrett",
  source = "Spread 0: F1/F2 side by side vs F3 (S11; EST reading of the kinematics). Lateral "
    .. "offsets F1/F2 +-25 and F3 0.8 mm from S9 GraspIt BH8-280 (same kinematics as 282, S11); "
    .. "distal section 23 x 20.5 mm (S9 link3.iv) = pad. EST: flexing tips modelled as linear "
    .. "along x (r 162 -> 0 from S9/S10 links), w 0-200 (theoretical ≈320 capped at 200), band 23",
  description = "Barrett BH8-282, spread 0 (F1+F2 vs F3), capped at 0-200 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 23,
  fingers = {
    { name = "F3", root_mm = { W_MAX / 2, 0.8 }, close_dir = { -1, 0 }, pad = PAD },
    { name = "F1", root_mm = { -W_MAX / 2, 25 }, close_dir = { 1, 0 }, pad = PAD },
    { name = "F2", root_mm = { -W_MAX / 2, -25 }, close_dir = { 1, 0 }, pad = PAD },
  },
}
