xg.image.load(select(1, ...) .. '/out/data/img.png'):save(select(1, ...) .. '/escaped-img.png')
