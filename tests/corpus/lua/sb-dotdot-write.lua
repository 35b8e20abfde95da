local f = assert(io.open(select(1, ...) .. '/out/../escaped-dotdot', 'w'))
f:write('x')
f:close()
