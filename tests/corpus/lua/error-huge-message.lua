error(('e'):rep(50000000))
