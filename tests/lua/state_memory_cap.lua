-- --max-mem-mb: a caught allocation failure lets the script go on; an uncaught one exits 1.
-- xgrasp-flags: --max-mem-mb 32
-- expect-exit: 1
-- expect-stdout: caught
-- expect-stderr: not enough memory
-- expect-stderr: --max-mem-mb 32
local ok, err = pcall(string.rep, "x", 1 << 30)
assert(not ok and err:find("not enough memory"), err)
print("caught")
local t = {}
for i = 1, 1e9 do t[i] = {i} end
