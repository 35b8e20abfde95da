-- xg.exit(code) ends the script with that code, through pcall and coroutines.
-- expect-exit: 3
-- reject-stdout: not reached
local co = coroutine.wrap(function()
  pcall(xg.exit, 3)
  print("not reached in the coroutine")
end)
pcall(co)
print("not reached")
