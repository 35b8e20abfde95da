assert(package.loadlib('libc.so.6', '*'))
