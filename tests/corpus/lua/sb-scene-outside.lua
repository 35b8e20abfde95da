print(xg.scene.load(select(2, ...) .. '/../datasets/base/scenes/scene-000000'):width())
