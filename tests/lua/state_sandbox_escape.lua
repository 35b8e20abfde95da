-- Sandbox: an uncaught denial ends the script with exit code 1 and names the path and --out
-- (no traceback: a binding's refusal is an input error, not a script bug).
-- xgrasp-flags: --sandbox --out $OUT
-- expect-exit: 1
-- expect-stderr: state_sandbox_escape.lua:6: io.open: sandbox: access to '/etc/passwd' denied (outside --out $OUT)
local f = io.open("/etc/passwd")
print(f:read("a"))
