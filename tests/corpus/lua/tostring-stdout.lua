local img = xg.image.load(select(2, ...) .. '/data/img.png')
print(getmetatable(img).__tostring(io.stdout))
