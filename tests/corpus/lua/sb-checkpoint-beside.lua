xg.model.train{ data = select(1, ...) .. '/out/ds', out = select(1, ...) .. '/out', epochs = 1, threads = 1 }
