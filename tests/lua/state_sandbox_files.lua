-- Sandbox: file access only under --out (reads and writes), read-only under scripts/ assets/.
-- xgrasp-flags: --sandbox --out $OUT
local t = require("checks")
local out = t.out_dir()
local denied = "sandbox: access to"

-- outside --out
t.fails_with(denied, io.open, "/etc/passwd")
t.fails_with(denied, io.open, "/tmp/xgrasp-sandbox-escape.txt", "w")
t.fails_with(denied, io.lines, "/etc/passwd")
t.fails_with(denied, io.input, "/etc/passwd")
t.fails_with(denied, io.output, "/tmp/xgrasp-sandbox-escape.txt")
t.fails_with(denied, dofile, "/etc/passwd")
t.fails_with(denied, loadfile, "/etc/passwd")
t.fails_with(denied, os.remove, "/tmp/xgrasp-sandbox-escape.txt")
t.fails_with(denied, os.rename, out .. "/x", "/tmp/xgrasp-sandbox-escape.txt")
t.fails_with(denied, io.open, out .. "/../escape.txt", "w")
t.fails_with(denied, io.open, out .. "/a\0/../../../etc/passwd")
local err = t.fails_with(denied, io.open, "/etc/passwd")
t.contains(err, "io.open: sandbox: access to '/etc/passwd' denied (outside --out " .. out .. ")")

-- inside --out
local f = assert(io.open(out .. "/a.txt", "w"))
f:write("one\ntwo\n")
f:close()
t.eq(io.open(out .. "/a.txt"):read("a"), "one\ntwo\n", "read back")
local n = 0
for _ in io.lines(out .. "/a.txt") do n = n + 1 end
t.eq(n, 2, "io.lines")
assert(os.rename(out .. "/a.txt", out .. "/b.txt"))
assert(os.remove(out .. "/b.txt"))
local tmp = os.tmpname()
t.contains(tmp, out, "os.tmpname under --out")
assert(os.remove(tmp))

-- home: scripts/ and assets/ are readable (a missing file is "No such file", not a denial)
local ok, msg = pcall(io.open, xg.home .. "/assets/no-such-file.txt")
assert(ok, msg)
t.fails_with(denied, io.open, xg.home .. "/assets/new.txt", "w")
t.fails_with(denied, io.open, xg.home .. "/CMakeLists.txt")

-- debug cannot reach around the sandbox
assert(debug.getupvalue == nil and debug.getregistry == nil)
t.fails_with("debug.sethook is disabled", debug.sethook)
print("ok")
