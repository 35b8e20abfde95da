local t = {}
local p = t
for i = 1, 100000 do p[1] = {} p = p[1] end
print(#xg.json.encode(t))
