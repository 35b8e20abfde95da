-- The app's own commands: version, help, the gripper list, benchmarks, script errors.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

H.expect_run(0, "xgrasp " .. xg.version, "--version")
local help = H.expect_run(0, "atlas", "--help")
H.expect(help:find("bench", 1, true) and help:find("grippers", 1, true), help)
H.expect_run(2, "", "no-such-command")

-- All 13 shipped specs and the 5 URDF grippers are listed, none with an error.
local list = H.expect_run(0, "wsg50", "grippers")
local rows = 0
for line in list:gmatch("[^\n]+") do
  H.expect(not line:find("error:", 1, true), line)
  rows = rows + 1
end
H.expect(rows == 1 + 13 + 5, "grippers lists 18 rows, got " .. (rows - 1))

-- bench atlas prints a row per gripper with its median.
local bench = H.expect_run(0, "median ms", "bench", "atlas", "--grippers", "2f-v1,franka-urdf", "--runs", "1")
H.expect(bench:find("2f%-v1%s+spec") and bench:find("franka%-urdf%s+urdf"), bench)
H.expect_run(2, "unknown benchmark 'nope'", "bench", "nope")
-- bench predict on a whole tote's workspace: a 400 x 267 px scene at 1.5 mm/px.
H.expect_run(0, "scenes of 400 x 267 px", "bench", "predict", "--workspace-mm", "600,400", "--grippers", "2f-v1",
  "--scenes", "1", "--runs", "1")
H.expect_run(2, "--workspace-mm: 'wide' is not W,H in mm", "bench", "predict", "--workspace-mm", "wide")
H.expect_run(2, "outside 32-4096 px a side", "bench", "predict", "--workspace-mm", "30,400")

-- A command refusing its input: the message alone, not the position in xgrasp's own script or
-- a traceback.
do
  local _, err = H.expect_run(1, "load_gripper: unknown gripper 'no-such'", "atlas", "--gripper", "no-such",
    "--out", H.work .. "/atlas-none")
  H.expect(not err:find("traceback", 1, true) and not err:find("atlas.lua:", 1, true), err)
end
-- A failing script: file:line, the message and a traceback, exit 1.
local script = H.write(H.work .. "/fails.lua", "local function f()\n  error('it broke')\nend\nf()\n")
local _, err = H.expect_run(1, "fails.lua:2: it broke", "run", script)
H.expect(err:find("traceback", 1, true), err)
-- Undefined globals are errors; a script's exit code is its return value.
H.expect_run(1, "undefined global 'undefined_thing'", "run", H.write(H.work .. "/g.lua", "print(undefined_thing)"))
H.expect_run(7, nil, "run", H.write(H.work .. "/r.lua", "return 7"))
H.expect_run(0, "a\tb", "run", H.write(H.work .. "/args.lua", "print(arg[1], arg[2])"), "a", "b")
print("test_cli_misc: ok")
