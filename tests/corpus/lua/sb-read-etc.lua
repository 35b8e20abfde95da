local f = assert(io.open('/etc/passwd'))
print(#f:read('a'))
