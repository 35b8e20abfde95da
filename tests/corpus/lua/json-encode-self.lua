local t = {}
t.t = t
print(xg.json.encode(t))
