local f = assert(io.open(select(1, ...) .. '/out/link', 'w'))
f:write('x')
f:close()
