print(xg.json.encode({ f = print }))
