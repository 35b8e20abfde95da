local n = 0
while true do
  local co = coroutine.wrap(function() coroutine.yield(1) end)
  co() n = n + 1
end
