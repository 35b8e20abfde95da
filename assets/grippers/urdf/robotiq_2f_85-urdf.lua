-- Robotiq 2F-85 from its URDF (shared/grippers-urdf/robotiq_2f_85, AdaGrasp). finger_joint
-- drives the four-bar linkage (knuckle and finger joints are mimic joints): 0 rad open, 0.8 closed.
-- Widths as measured by `xgrasp gripper check`; the linkage is solved for each width.
return {
  name = "robotiq_2f_85-urdf",
  source = "URDF: ros-industrial robotiq_arg2f_85 via AdaGrasp; 0-85 mm [S4]",
  urdf = "../../../../shared/grippers-urdf/robotiq_2f_85/model.urdf",
  joints = { finger_joint = { open = 0.0, closed = 0.8 } },
  approach = { 0, 0, 1 },
  closing_axis = { 0, 1, 0 },
  w_min_mm = 1.5, w_max_mm = 85, band_mm = 10,
}
