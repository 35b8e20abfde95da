-- With --allow-exec the process functions work.
-- xgrasp-flags: --allow-exec
local t = require("checks")
t.eq(os.execute("true"), true, "os.execute")
local p = assert(io.popen("echo hi"))
t.eq(p:read("l"), "hi", "io.popen")
p:close()
t.eq(type(package.loadlib), "function", "package.loadlib")
