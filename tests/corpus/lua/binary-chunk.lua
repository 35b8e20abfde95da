local f = assert(load('\27Lua\84\0garbage', 'x', 'b'))
f()
