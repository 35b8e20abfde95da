local img = xg.image.load(select(2, ...) .. '/data/img.png')
return getmetatable(img).__index.width(1)
