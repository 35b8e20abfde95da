local r = debug.getregistry()
for k, v in pairs(r) do print(k) end
