xg.json.write(select(1, ...) .. '/escaped-json.json', { a = 1 })
