local s = ('a'):rep(30000)
print(s:find('.-.-.-.-.-.-b'))
