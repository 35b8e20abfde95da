return { name = 'x',
