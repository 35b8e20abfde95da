local v = xg.json.decode(('['):rep(50) .. (']'):rep(50))
print(type(v))
