local s = ('a'):rep(20000)
local r = s:find('.-.-.-.-.-b')
return {}
