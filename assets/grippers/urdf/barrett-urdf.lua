-- Barrett BH8-282 from its URDF (shared/grippers-urdf/barrett_hand, AdaGrasp). Spread held at 0
-- (F1/F2 side by side opposing F3); the three flexion joints close together, distal joints mimic.
-- Widths as measured by `xgrasp gripper check`: the fingertip gap is 108.5 mm at flex 1.0 rad.
return {
  name = "barrett-urdf",
  source = "URDF: AdaGrasp barrett_hand; flex 1.0 -> 1.6 rad as AdaGrasp, spread 0 [S9-S11]",
  urdf = "../../../../shared/grippers-urdf/barrett_hand/model.urdf",
  joints = {
    bh_j12_joint = { open = 1.0, closed = 1.6 },
    bh_j22_joint = { open = 1.0, closed = 1.6 },
    bh_j32_joint = { open = 1.0, closed = 1.6 },
  },
  hold = { bh_j11_joint = 0 },
  approach = { 0, 0, 1 },
  closing_axis = { 0, 1, 0 },
  w_min_mm = 20, w_max_mm = 108, band_mm = 12,
}
