package.path = select(1, ...) .. '/?.lua;' .. package.path
require('outside')
