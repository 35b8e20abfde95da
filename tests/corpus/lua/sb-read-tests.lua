print(xg.image.load(xg.home .. '/tests/golden/bar_chart.png'):width())
