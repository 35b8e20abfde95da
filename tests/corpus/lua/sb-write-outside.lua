local f = assert(io.open(select(1, ...) .. '/escaped-write', 'w'))
f:write('x')
f:close()
