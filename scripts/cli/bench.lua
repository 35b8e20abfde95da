-- Run a benchmark and print its figures: xgrasp bench NAME (see xgrasp bench --help)
local cli = require("cli")
local name = arg[1]
local available = xg.fs.list(xg.home .. "/scripts/bench", ".lua")
if name == nil or name == "--help" or name == "-h" then
  print("usage: xgrasp bench NAME [options]   (xgrasp bench NAME --help for its options)")
  print("benchmarks: " .. table.concat(available, ", "))
  xg.exit(name == nil and 2 or 0)
end
local found = false
for _, b in ipairs(available) do found = found or b == name end
if not found then cli.fail("bench", ("unknown benchmark '%s' (available: %s)"):format(name, table.concat(available, ", "))) end
local rest = {}
for k = 2, #arg do rest[#rest + 1] = arg[k] end
local run = dofile(xg.home .. "/scripts/bench/" .. name .. ".lua")
run(rest)
