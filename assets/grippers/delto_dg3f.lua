-- delto_dg3f: Tesollo Delto DG-3F three-finger hand (novel test gripper).
--
-- Mode: radial 120 deg grasp. All palm-normal M1 joints are at 0, so each finger flexes in the
-- radial plane through its root (EST reading of S13). The 2-vs-1 mode the M1 ranges also allow
-- is not modelled.
-- Layout (top-down, gripper frame = S13 palm frame, mm): roots on r = 26.5 at 0, +120 and
-- -120 deg, F1 (26.5, 0), F2/F3 (-13.3, ±23.0). W is the diameter of the circle through the
-- contact points.
-- Closing law: the fingers flex (M2 ±101, M3 -9..145, M4 -13..116 deg; links 20.2 out / 31.4 up,
-- 43.4, distal ≈45-62, S13). Seen from above, the tip moves radially, so it is modelled as
-- linear towards the centre (default close_dir), default travel (160 - 20)/2 = 70 mm.
-- w_max: no rated opening was found (S13 only). The fingers (≈130 mm from root to tip) can
-- splay far wider, so a practical working range of 160 mm is chosen (EST). With the fingers
-- upright the tips are at r ≈ 26.5 + 20.2 = 46.7; r = 80 needs a ≈22 deg outward splay.
-- w_min 20 (EST): the tips meet at the centre. At r = 10 a pad's front corner is at
-- atan(10/10) = 45 deg < 60 deg, so the three pads do not overlap.
-- Numbers and where they came from (keys = sources of shared/reference/gripper-specs.md):
--   root angles 0/±120 (r 26.5)   S13 (delto_gripper_3f.urdf)
--   w 20-160                      EST (working range chosen; S13 gives none)
--   pad 20 x 27                   EST (S13 DG3F tip mesh ≈20 across x 27 thick)
--   band 20                       EST (≈ tip width; the rounded tip runs to ≈62-65 mm, S13)

local W_MIN, W_MAX = 20, 160

local function at_open(deg)
  local r = W_MAX / 2
  return { r * math.cos(math.rad(deg)), r * math.sin(math.rad(deg)) }
end

local PAD = { across_mm = 20, thick_mm = 27 }

return {
  name = "delto_dg3f",
  source = "Radial 120 deg mode, M1 = 0. S13 delto_gripper_3f.urdf: roots on r 26.5 at 0/+-120 deg "
    .. "(F1 (26.5, 0), F2/F3 (-13.3, +-23.0)). EST: flexing tips modelled as radial linear, "
    .. "w 20-160 (working range chosen, no rated opening found), pad 20 x 27 (S13 tip mesh), band 20",
  description = "Tesollo Delto DG-3F, radial 3-finger grasp, 20-160 mm",
  w_min_mm = W_MIN,
  w_max_mm = W_MAX,
  band_mm = 20,
  fingers = {
    { name = "F1", root_mm = at_open(0), pad = PAD },    -- (80, 0)
    { name = "F2", root_mm = at_open(120), pad = PAD },  -- (-40, 69.3)
    { name = "F3", root_mm = at_open(-120), pad = PAD }, -- (-40, -69.3)
  },
}
