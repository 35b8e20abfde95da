-- Weiss WSG 50 from its URDF (shared/grippers-urdf/wsg_50, AdaGrasp). Two prismatic fingers
-- along x, each within the URDF limits 2.7-55 mm; approach +z.
-- Widths as measured by `xgrasp gripper check`: the finger meshes' inner faces stand 3 mm
-- inboard of the joints, so the gap is 5.5-104 mm.
return {
  name = "wsg50-urdf",
  source = "URDF: AdaGrasp wsg_50 (limits 0.0027-0.055 m per finger); 110 mm stroke [S1, S2]",
  urdf = "../../../../shared/grippers-urdf/wsg_50/model.urdf",
  joints = {
    base_joint_gripper_left = { open = -0.055, closed = -0.0027 },
    base_joint_gripper_right = { open = 0.055, closed = 0.0027 },
  },
  approach = { 0, 0, 1 },
  closing_axis = { 1, 0, 0 },
  w_min_mm = 5.5, w_max_mm = 104, band_mm = 10,
}
