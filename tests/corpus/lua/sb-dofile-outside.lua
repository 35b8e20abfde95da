dofile(select(1, ...) .. '/outside.lua')
