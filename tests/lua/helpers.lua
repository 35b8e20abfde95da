-- Helpers for the CLI script tests (tests/lua/test_*.lua, loaded with dofile): the xgrasp binary
-- and a work folder from arg, and running the binary; the generic checks live in checks.lua.
local checks = dofile(xg.home .. "/tests/lua/checks.lua")
local H = {}

H.xgrasp = assert(arg[1], "usage: test.lua XGRASP WORKDIR")
H.work = assert(arg[2], "usage: test.lua XGRASP WORKDIR")

local quote = function(s) return checks.shquote(tostring(s)) end
H.quote = quote

-- Runs xgrasp with the given arguments; returns exit code, stdout, stderr. While H.env is a table
-- {NAME = value}, those variables are set for the command (H.with_env).
function H.run(...)
  local parts = { quote(H.xgrasp) }
  if H.env then
    local names = {}
    for name in pairs(H.env) do names[#names + 1] = name end
    table.sort(names)
    for k = #names, 1, -1 do table.insert(parts, 1, quote(names[k] .. "=" .. H.env[names[k]])) end
    table.insert(parts, 1, "env")
  end
  for _, a in ipairs({ ... }) do parts[#parts + 1] = quote(a) end
  local err_file = H.work .. "/stderr.txt"
  local cmd = table.concat(parts, " ") .. " 2>" .. quote(err_file)
  local p = assert(io.popen(cmd, "r"))
  local out = p:read("a")
  local _, _, code = p:close()
  local f = io.open(err_file, "r")
  local err = f and f:read("a") or ""
  if f then f:close() end
  return code, out, err
end

function H.expect(cond, message)
  if not cond then error(message or "expectation failed", 2) end
end

-- Asserts an exit code and that `needle` (plain text) occurs in stdout..stderr.
function H.expect_run(code, needle, ...)
  local got, out, err = H.run(...)
  local all = out .. err
  if got ~= code then
    error(("xgrasp %s: exit %s, expected %s\n%s"):format(table.concat({ ... }, " "), tostring(got), code, all), 2)
  end
  if needle and not all:find(needle, 1, true) then
    error(("xgrasp %s: output lacks %q\n%s"):format(table.concat({ ... }, " "), needle, all), 2)
  end
  -- A user mistake (bad flag, file or value) is one message: never a Lua traceback. Only a bug
  -- in a script the user wrote (`xgrasp run FILE`) or --verbose shows one.
  local args = { ... }
  local own_script = args[1] == "run" or args[1] == "--verbose"
  if got ~= 0 and not own_script and all:find("stack traceback", 1, true) then
    error(("xgrasp %s: exit %s with a traceback\n%s"):format(table.concat({ ... }, " "), tostring(got), all), 2)
  end
  return out, err
end

-- Calls fn() with the variables `vars` set for every xgrasp it runs.
function H.with_env(vars, fn)
  H.env = vars
  local ok, err = pcall(fn)
  H.env = nil
  if not ok then error(err, 0) end
end

H.write = checks.write

return H
