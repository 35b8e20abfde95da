-- delto_dg4f: Tesollo Delto DG-4F four-finger hand (novel test gripper).
--
-- Mode: 2 x 2 opposed. Fingers 2/3 are fixed to the palm. Fingers 1/4 ride on four-bar swing
-- arms (pivots (0, ±25.2) and (-7.5, ±19.2), 0-166 / 0-143 deg, S14). With the arms at 0, the
-- roots of fingers 1/4 are at (+17.0, ±15.0) (FK, EST) and face fingers 2/3 ≈33 mm away. The
-- arms stay at 0 in this mode, so no palm-plane rotation is modelled.
-- Layout (top-down, mm): the S14 palm frame, shifted 0.55 mm in x so that the origin lies midway
-- between the opposed roots (17.0 and -15.9). Fingers 1/4 are on +x at y = ±15, fingers 2/3 on
-- -x at y = ±15. Which of 1/4 (and of 2/3) is at +y is assumed. W is the x gap between the
-- contact lines.
-- Closing law: the fingers flex (abduction ±90, three flexion joints ±90; links 37.8 / 38.8 /
-- 38.8, tip 24.9, S14). Seen from above, the tips move along the closing axis, so they are
-- modelled as linear along ±x, default travel (120 - 0)/2 = 60 mm.
-- w_max: no rated opening was found. The fingers are ≈140 mm long and flex ±90 deg, so the
-- geometric range is far larger; a working range of 120 mm is chosen (EST, ≈30 deg outward tilt
-- at the first flexion joint). w_min 0: opposed pads meet face to face, as on a parallel jaw.
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   fixed roots (-15.9, ±15.0), swing-arm roots (+17.0, ±15.0)   S14 (dg4f.urdf; swing roots FK, EST)
--   w 0-120            EST (working range chosen; S14 gives none)
--   pad 20 x 20        EST (not measured; ≈20 across by analogy with the DG-3F tip, S13)
--   band 24.9          S14 (tip link 24.9 mm, the part along the approach axis near the object)

local W_MIN, W_MAX = 0, 120
local PAIR_Y = 15.0
local PAD = { across_mm = 20, thick_mm = 20 }

return {
  name = "delto_dg4f",
  source = "2x2 opposed mode, swing arms at 0. S14 dg4f.urdf: fixed fingers 2/3 at (-15.9, +-15.0), "
    .. "swing-arm fingers 1/4 at (+17.0, +-15.0) (FK, EST); origin shifted 0.55 mm to the midpoint; "
    .. "tip link 24.9 -> band. EST: flexing tips modelled as linear along x, w 0-120 (working range "
    .. "chosen, none found), pad 20 x 20 (not measured; DG-3F-like tip, S13)",
  description = "Tesollo Delto DG-4F, 2 fixed vs 2 swing-arm fingers, 0-120 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 24.9,
  fingers = {
    { name = "f1", root_mm = { W_MAX / 2, PAIR_Y }, close_dir = { -1, 0 }, pad = PAD },
    { name = "f4", root_mm = { W_MAX / 2, -PAIR_Y }, close_dir = { -1, 0 }, pad = PAD },
    { name = "f2", root_mm = { -W_MAX / 2, PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
    { name = "f3", root_mm = { -W_MAX / 2, -PAIR_Y }, close_dir = { 1, 0 }, pad = PAD },
  },
}
