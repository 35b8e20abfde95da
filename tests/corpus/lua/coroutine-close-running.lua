local co
co = coroutine.create(function() coroutine.close(co) end)
local ok, e = coroutine.resume(co)
if not ok then error(e, 0) end
error('closed itself')
