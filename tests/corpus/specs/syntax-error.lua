return { name = 
