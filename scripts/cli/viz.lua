-- Make a diagnostic image: xgrasp viz NAME [options] (see xgrasp viz --help). Each image is a
-- script in scripts/viz/NAME.lua that returns a function of its arguments.
local cli = require("cli")
local name = arg[1]
local available = xg.fs.list(xg.home .. "/scripts/viz", ".lua")
if name == nil or name == "--help" or name == "-h" then
  print("usage: xgrasp viz NAME [options]   (xgrasp viz NAME --help for its options)")
  print("images: " .. table.concat(available, ", "))
  xg.exit(name == nil and 2 or 0)
end
local found = false
for _, v in ipairs(available) do found = found or v == name end
if not found then
  cli.fail("viz", ("unknown image '%s' (available: %s)"):format(name, table.concat(available, ", ")))
end
local rest = {}
for k = 2, #arg do rest[#rest + 1] = arg[k] end
local run = dofile(xg.home .. "/scripts/viz/" .. name .. ".lua")
run(rest)
