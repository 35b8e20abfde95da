-- Franka Hand from its URDF (shared/grippers-urdf/franka, AdaGrasp's copy of franka_ros).
-- Prismatic fingers, 0-40 mm each (panda_finger_joint2 mimics joint1); approach +z, closing +-y.
-- Widths as measured by `xgrasp gripper check`: the collision meshes leave 2.5 mm at closed.
return {
  name = "franka-urdf",
  source = "URDF: franka_ros franka_hand via AdaGrasp; joint limits 0-0.04 m per finger [S3]",
  urdf = "../../../../shared/grippers-urdf/franka/model.urdf",
  joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } },
  approach = { 0, 0, 1 },
  closing_axis = { 0, 1, 0 },
  w_min_mm = 2.5, w_max_mm = 80, band_mm = 10,
}
