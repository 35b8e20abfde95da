-- Sandbox: an uncaught denial ends the script with exit code 1 and names the path and --out.
-- xgrasp-flags: --sandbox --out $OUT
-- expect-exit: 1
-- expect-stderr: state_sandbox_escape.lua:6: io.open: sandbox: access to '/etc/passwd' denied (outside --out $OUT)
-- expect-stderr: stack traceback:
local f = io.open("/etc/passwd")
print(f:read("a"))
