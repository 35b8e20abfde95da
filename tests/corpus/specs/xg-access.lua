return xg.gripper.load('2f-v1')
