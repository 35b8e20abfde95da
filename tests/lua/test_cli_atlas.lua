-- xgrasp atlas end to end: outputs, cache reuse, and every kind of bad input.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local out = H.work .. "/atlas"

-- A spec gripper: sheet + cache file, and the cache file loads back with the same shape.
local stdout = H.expect_run(0, "computed", "atlas", "--gripper", "wsg50", "--out", out)
H.expect(stdout:find(out .. "/wsg50-atlas.png", 1, true), stdout)
local sheet = xg.image.load(out .. "/wsg50-atlas.png")
H.expect(sheet:width() > 12 * 64 and sheet:height() > 72 * 64, "contact sheet has all 864 tiles")
local a = xg.atlas.load(out .. "/wsg50.xga")
H.expect(a:gripper() == "wsg50" and math.abs(a:mm_per_px() - 1.5) < 1e-12)
for i = 0, 71, 6 do
  local m, p = a:count(i, 11)
  H.expect(m > 0 and p > m, "path sweeps beyond the mask at full open")
end
-- The second run comes from the cache; another resolution does not.
H.expect_run(0, "from cache", "atlas", "--gripper", "wsg50", "--out", out)
H.expect_run(0, "2.00 mm/px, computed", "atlas", "--gripper", "wsg50", "--res-mm", "2", "--out", out)

-- A URDF gripper by name, and a spec by path.
H.expect_run(0, "3 fingers", "atlas", "--gripper", "robotiq_3f-urdf", "--out", out, "--angle-stride", "12")
H.expect_run(0, "2f-v1", "atlas", "--gripper", xg.home .. "/assets/grippers/2f-v1.lua", "--out", out)

-- Bad usage: exit 2 and a pointer to --help.
H.expect_run(2, "--out is required", "atlas", "--gripper", "wsg50")
H.expect_run(2, "--res-mm expects a number", "atlas", "--gripper", "wsg50", "--res-mm", "fine", "--out", out)
H.expect_run(2, "--res-mm must be >= 0.1", "atlas", "--gripper", "wsg50", "--res-mm", "0", "--out", out)
H.expect_run(2, "unknown option --colour", "atlas", "--gripper", "wsg50", "--colour", "red", "--out", out)
H.expect_run(0, "usage: xgrasp atlas", "atlas", "--help")

-- Bad grippers: exit 1, the message names the file or the gripper and the problem.
H.expect_run(1, "unknown gripper 'wsg51'", "atlas", "--gripper", "wsg51", "--out", out)
H.expect_run(1, "does not exist", "atlas", "--gripper", H.work .. "/none.lua", "--out", out)
local bad = H.write(H.work .. "/bad.lua", [[
return { name = "bad", source = "test", w_min_mm = 50, w_max_mm = 20, band_mm = 5,
  fingers = { { root_mm = { 10, 0 }, pad = { across_mm = 5, thick_mm = 5 } } } }
]])
H.expect_run(1, "gripper spec '" .. bad .. "': w_max_mm", "atlas", "--gripper", bad, "--out", out)
local nan = H.write(H.work .. "/nan.lua", [[
return { name = "nan", source = "test", w_min_mm = 0, w_max_mm = 20, band_mm = 0/0,
  fingers = { { root_mm = { 10, 0 }, pad = { across_mm = 5, thick_mm = 5 } } } }
]])
H.expect_run(1, "band_mm must be a finite number", "atlas", "--gripper", nan, "--out", out)
local urdf = H.write(H.work .. "/arm.lua", ([[
return { name = "arm", source = "test", urdf = "%s/../shared/grippers-urdf/franka/model.urdf",
  joints = { wrist = { open = 1, closed = 0 } }, approach = { 0, 0, 1 }, closing_axis = { 0, 1, 0 },
  w_min_mm = 0, w_max_mm = 80 }
]]):format(xg.home))
H.expect_run(1, "joint 'wrist' is not in", "atlas", "--gripper", urdf, "--out", out)
-- An output path that is a file.
H.write(H.work .. "/afile", "x")
H.expect_run(1, "cannot create", "atlas", "--gripper", "wsg50", "--out", H.work .. "/afile")
print("test_cli_atlas: ok")
