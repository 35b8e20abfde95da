-- The xgrasp command line: global flags, usage errors (exit 2), subcommand scripts, help, repl.
-- xgrasp-flags: --allow-exec --out $OUT
local t = require("checks")
local exe = assert(os.getenv("XGRASP"), "run through run_lua_tests.sh (needs $XGRASP)")
local out = t.out_dir()
local q = t.shquote

local function xgrasp(args, stdin)
  local cmd = "XGRASP_HISTORY= " .. q(exe) .. " " .. args
  if stdin then return t.sh("printf '%s' " .. q(stdin) .. " | " .. cmd) end
  return t.sh(cmd .. " </dev/null")
end
local function expect(code, args, part, stdin)
  local got, text = xgrasp(args, stdin)
  if got ~= code then
    error(("xgrasp %s: exit %s, expected %s\n%s"):format(args, got, code, text), 2)
  end
  if part and not text:find(part, 1, true) then
    error(("xgrasp %s: output lacks %q\n%s"):format(args, part, text), 2)
  end
  return text
end

-- version and help
local _, version = xgrasp("--version")
assert(version:match("^xgrasp %d+%.%d+"), version)
local help = expect(0, "--help", "run FILE [ARGS...]")
t.contains(help, "repl")
t.contains(help, "--sandbox")

-- usage errors: exit 2 with a message
local script = t.write(out .. "/hello.lua", "print('hello', ...)\n")
expect(2, "", "missing COMMAND")
expect(2, "--bogus run " .. q(script), "unknown option '--bogus'")
expect(2, "run", "run: missing FILE.lua")
expect(2, "--sandbox run " .. q(script), "--sandbox requires --out DIR")
expect(2, "--timeout abc run " .. q(script), "--timeout expects seconds > 0, got 'abc'")
expect(2, "--max-mem-mb 0 run " .. q(script), "--max-mem-mb expects a whole number")
expect(2, "--allow-exec=yes run " .. q(script), "--allow-exec takes no value")
expect(2, "no-such-command", "unknown command 'no-such-command'")
expect(2, "../escape", "bad command name")
expect(2, "repl extra", "repl: unexpected argument 'extra'")
expect(2, "--out a run " .. q(script) .. " --out b", "--out given twice")

-- run: flags before and right after `run`; args reach the script
expect(0, "run " .. q(script) .. " a b", "hello\ta\tb")
expect(0, "run --timeout 5 " .. q(script) .. " --timeout x", "hello\t--timeout\tx")
expect(0, "--out " .. q(out .. "/o") .. " run " .. q(script), "hello\t--out\t" .. out .. "/o")

-- exit codes and reports
local function exit_of(code) return (xgrasp("run " .. q(t.write(out .. "/c.lua", code)))) end
t.eq(exit_of("return 5"), 5, "return 5")
t.eq(exit_of("xg.exit(6)"), 6, "xg.exit(6)")
t.eq(exit_of("os.exit(false)"), 1, "os.exit(false)")
t.eq(exit_of("error({})"), 1, "table error")
t.eq(exit_of("error()"), 1, "nil error")
t.eq(exit_of("local function r() return 1 + r() end r()"), 1, "stack overflow")
t.eq(exit_of("setmetatable({}, {__gc = function() error('x') end}) collectgarbage()"), 0, "__gc")
expect(1, "run " .. q(t.write(out .. "/c.lua", "error({})")), "(error object is a table value)")
expect(124, "--timeout 0.2 run " .. q(t.write(out .. "/c.lua", "while true do end")),
       "timeout: script exceeded --timeout 0.2 s")
-- code the hook cannot stop (a __gc metamethod runs without hooks): the watchdog ends it
local stuck = t.write(out .. "/c.lua",
  "setmetatable({}, {__gc = function() while true do end end}) collectgarbage()")
expect(124, "--timeout 0.2 run " .. q(stuck), "did not stop")

-- the sandbox takes --out from the script's own arguments too
local sandboxed = t.write(out .. "/sb.lua", "assert(io.open(arg[2] .. '/x.txt', 'w')):close()\n" ..
  "print(pcall(io.open, '/etc/passwd'))\n")
expect(0, "--sandbox run " .. q(sandboxed) .. " --out " .. q(out .. "/sb"),
       "sandbox: access to '/etc/passwd' denied")

-- subcommands: <scripts>/cli/NAME.lua, summaries from the first comment line
local scripts = out .. "/scripts"
assert(os.execute("mkdir -p " .. q(scripts .. "/cli") .. " " .. q(scripts .. "/lib")))
t.write(scripts .. "/cli/greet.lua", [[
-- Greet the arguments.
local util = require("util")
if arg[1] == "--help" then print("usage: xgrasp greet NAME...") return 0 end
print(util.greeting .. " " .. table.concat(arg, ","))
]])
t.write(scripts .. "/lib/util.lua", "return {greeting = 'hi'}\n")
t.write(scripts .. "/cli/plain.lua", "return 0\n")
local listing = expect(0, "--scripts " .. q(scripts) .. " --help", "greet")
t.contains(listing, "Greet the arguments.")
t.contains(listing, "(no description)")
expect(0, "--scripts " .. q(scripts) .. " greet a b", "hi a,b")
expect(0, "--scripts " .. q(scripts) .. " greet --help", "usage: xgrasp greet")
expect(0, "--scripts " .. q(scripts) .. " help greet", "usage: xgrasp greet")
expect(0, "--scripts " .. q(scripts) .. " help run", "usage: xgrasp [OPTIONS] run")
expect(2, "--scripts " .. q(scripts) .. " help nope", "unknown command 'nope'")

-- repl: expressions print, statements run, errors do not end it, xg.exit does
expect(0, "repl", "2\n", "x = 1 + 1\nx\n")
expect(0, "repl", "6", "function f(a)\n  return a * 2\nend\nf(3)\n")
expect(0, "repl", "still here", "nope\nprint('still here')\n")
expect(4, "repl", nil, "xg.exit(4)\nprint('no')\n")
print("ok")
