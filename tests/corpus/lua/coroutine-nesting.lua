local function nest(n)
  local co = coroutine.create(function() return nest(n + 1) end)
  local ok, e = coroutine.resume(co)
  if not ok then error(e, 0) end
  return e
end
nest(1)
