xg.gripper.load('2f-v1'):atlas{ cache_dir = select(1, ...) .. '/escaped-cache' }
