local a = xg.gripper.load('2f-v1'):atlas()
print(a:mm_per_px())
