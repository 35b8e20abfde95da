-- Reproduce a table of the paper: xgrasp eval --table N [options] (xgrasp eval --table N --help);
-- the studies beside them (--calibrate, --choose, --peaks, --reliability DIR) and real frames
-- (--real DIR).
local cli = require("cli")

-- Each table is scripts/eval/table<N>.lua returning function(argv).
local tables = {}
for _, name in ipairs(xg.fs.list(xg.home .. "/scripts/eval", ".lua")) do
  local n = name:match("^table(%d+)$")
  if n then tables[#tables + 1] = tonumber(n) end
end
table.sort(tables)
local listed = table.concat(tables, ", ")

-- Studies beside the tables: scripts/eval/<name>.lua, chosen by --<name>.
local studies = {
  calibrate = "fit the default predictor's score to its success on validation seeds (calibration.json)",
  choose = "fleet choice: xgrasp choose against the fleet's average and best single gripper",
  peaks = "how predict --method awp should choose among the GPP's peaks (blur, number, ranking)",
  reliability = "redraw the reliability diagrams of a Table 1 folder: --reliability DIR",
}
for name in pairs(studies) do
  if arg[1] == "--" .. name then
    local rest = {}
    for k = 2, #arg do rest[#rest + 1] = arg[k] end
    if name == "reliability" then
      local dir = rest[1]
      if dir == nil or dir:sub(1, 2) == "--" then cli.fail("eval", "--reliability needs a Table 1 folder (with trials.json)") end
      local ok, text = pcall(require("reliability").write, dir)
      if not ok then
        io.stderr:write("xgrasp eval: " .. tostring(text) .. "\n")
        xg.exit(1)
      end
      io.write(text)
      xg.exit(0)
    end
    dofile(xg.home .. "/scripts/eval/" .. name .. ".lua")(rest)
    xg.exit(0)
  end
end

-- Real frames: xgrasp eval --real DIR [options] (scripts/eval/real.lua reads --real itself).
for _, a in ipairs(arg) do
  if a == "--real" or a:match("^%-%-real=") then
    dofile(xg.home .. "/scripts/eval/real.lua")(arg)
    xg.exit(0)
  end
end

local number, rest = nil, {}
local k = 1
while k <= #arg do
  local a = arg[k]
  if a == "--table" then
    number = arg[k + 1]
    if number == nil then cli.fail("eval", "--table needs a number (available: " .. listed .. ")") end
    k = k + 2
  else
    local v = a:match("^%-%-table=(.*)$")
    if v then number = v else rest[#rest + 1] = a end
    k = k + 1
  end
end
if number == nil then
  print("usage: xgrasp eval --table N [options]   (xgrasp eval --table N --help for its options)")
  print("       xgrasp eval --real DIR [options]  (xgrasp eval --real DIR --help)")
  print("Reproduces a table of the paper and writes results.json and a markdown table under --out.")
  print("tables: " .. listed)
  print("also:   --calibrate, --choose, --reliability DIR (xgrasp eval --choose --help)")
  print(("  --%-12s %s"):format("real DIR", "every method on real RGB-D frames with their own ground truth (masks or a background capture)"))
  for _, name in ipairs({ "calibrate", "choose", "reliability" }) do print(("  --%-12s %s"):format(name, studies[name])) end
  local asked = rest[1] == "--help" or rest[1] == "-h"
  xg.exit(asked and 0 or 2)
end
local n = tonumber(number)
local found = false
for _, t in ipairs(tables) do found = found or t == n end
if not found then cli.fail("eval", ("no table '%s' (available: %s)"):format(number, listed)) end
local run = dofile(xg.home .. "/scripts/eval/table" .. n .. ".lua")
run(rest)
