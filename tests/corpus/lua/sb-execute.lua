assert(os.execute('touch ' .. select(1, ...) .. '/escaped-exec'))
