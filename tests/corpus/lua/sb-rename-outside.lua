assert(os.rename(select(1, ...) .. '/out/data/img.png', select(1, ...) .. '/escaped-renamed.png'))
