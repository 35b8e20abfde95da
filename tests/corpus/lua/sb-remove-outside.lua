assert(os.remove(select(1, ...) .. '/victim'))
