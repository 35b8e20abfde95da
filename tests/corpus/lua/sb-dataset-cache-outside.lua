xg.dataset.create{ out = select(1, ...) .. '/out/ds', scenes = 1, grippers = { '2f-v1' }, camera = false, cache_dir = select(1, ...) .. '/escaped-dcache' }
