-- --timeout: a runaway loop stops with exit code 124 even inside pcall, xpcall and coroutines.
-- xgrasp-flags: --timeout 0.5
-- expect-exit: 124
-- expect-stderr: timeout: script exceeded --timeout 0.5 s
-- expect-stdout: started
-- reject-stdout: after
print("started")
io.stdout:flush()
local co = coroutine.wrap(function()
  pcall(function() while true do end end)
  while true do end
end)
print(pcall(co))
print(xpcall(function() while true do end end, function(m) while true do end end))
print("after")
