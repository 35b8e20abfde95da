-- Robotiq 3-Finger from its URDF (shared/grippers-urdf/robotiq_3f, AdaGrasp), Basic mode: the
-- scissor joints held at 0, joint_1 and joint_3 of all three fingers moving together.
-- Palm frame: approach +y,
-- finger A (middle) at +x opposing B/C at -x.
-- Widths as measured by `xgrasp gripper check`: the fingertip gap reaches 145.5 mm at these joint
-- values (the rated 155 mm needs the distal phalanx tilted further open).
return {
  name = "robotiq_3f-urdf",
  source = "URDF: ros-industrial robotiq_3f via AdaGrasp [S6]; Basic mode; joint_1 0.3 -> 0.8 rad with joint_3 -0.9 -> -0.45 rad (within the URDF ranges, distal phalanx kept near upright): fingertip centres +-83 mm open, meeting at closed; 155 mm rated opening (EST, S8)",
  urdf = "../../../../shared/grippers-urdf/robotiq_3f/model.urdf",
  joints = {
    finger_1_joint_1 = { open = 0.3, closed = 0.8 },
    finger_2_joint_1 = { open = 0.3, closed = 0.8 },
    finger_middle_joint_1 = { open = 0.3, closed = 0.8 },
    finger_1_joint_3 = { open = -0.9, closed = -0.45 },
    finger_2_joint_3 = { open = -0.9, closed = -0.45 },
    finger_middle_joint_3 = { open = -0.9, closed = -0.45 },
  },
  hold = { palm_finger_1_joint = 0, palm_finger_2_joint = 0 },
  approach = { 0, 1, 0 },
  closing_axis = { 1, 0, 0 },
  w_min_mm = 0, w_max_mm = 145, band_mm = 12,
}
