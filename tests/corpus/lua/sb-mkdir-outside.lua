xg.fs.mkdir(select(1, ...) .. '/escaped-dir')
