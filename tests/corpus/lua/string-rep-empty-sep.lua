local s = string.rep('', 2^50, '')
