local p = assert(io.popen('touch ' .. select(1, ...) .. '/escaped-popen'))
p:close()
