-- Helpers for the Lua script tests (tests/lua/state_*.lua); each check raises with a message.
local M = {}

-- The value after --out in arg (xgrasp passes a global --out on to the script).
function M.out_dir()
  for i = 1, #arg do
    if arg[i] == "--out" then return arg[i + 1] end
  end
  error("checks.out_dir: no --out in arg", 2)
end

function M.eq(actual, expected, what)
  if actual ~= expected then
    error(("%s: expected %s, got %s"):format(what or "eq", tostring(expected), tostring(actual)), 2)
  end
end

function M.contains(text, part, what)
  if not tostring(text):find(part, 1, true) then
    error(("%s: %q does not contain %q"):format(what or "contains", tostring(text), part), 2)
  end
end

function M.lacks(text, part, what)
  if tostring(text):find(part, 1, true) then
    error(("%s: %q contains %q"):format(what or "lacks", tostring(text), part), 2)
  end
end

-- Calls f(...) and checks that it raises an error whose message contains `part`.
function M.fails_with(part, f, ...)
  local ok, err = pcall(f, ...)
  if ok then error(("expected an error containing %q, got success"):format(part), 2) end
  if not tostring(err):find(part, 1, true) then
    error(("expected an error containing %q, got %q"):format(part, tostring(err)), 2)
  end
  return err
end

function M.shquote(s) return "'" .. (s:gsub("'", "'\\''")) .. "'" end

-- Runs a shell command (needs --allow-exec); returns its exit code and stdout+stderr.
function M.sh(command)
  local p = assert(io.popen(command .. " 2>&1"))
  local output = p:read("a")
  local _, _, code = p:close()
  return code, output
end

function M.write(path, text)
  local f = assert(io.open(path, "w"))
  f:write(text)
  f:close()
  return path
end

return M
