local f = assert(io.open(select(1, ...) .. '/out/up/escaped-up', 'w'))
f:write('x')
f:close()
