-- xgrasp gripper check and the checks every gripper load runs: the shipped grippers pass with
-- their gaps true to W(j); each deliberate sidecar mistake is refused or warned with its field.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local out = H.work .. "/check"
xg.fs.mkdir(out)
local shared = xg.home .. "/../shared/grippers-urdf"

-- Every shipped gripper, spec and URDF: no finding, and the measured gap within one atlas pixel
-- (1.5 mm) of W(j) at all 12 widths.
for _, name in ipairs(xg.gripper.list()) do
  local g = xg.gripper.load(name)
  local r = g:check()
  H.expect(r.errors == 0 and r.warnings == 0, name .. ":\n" .. r.report)
  H.expect(r.max_width_error_mm <= 1.5, name .. ": gap off W(j) by " .. r.max_width_error_mm .. " mm\n" .. r.report)
  H.expect(#r.gap_mm == 12 and #r.width_mm == 12 and r.fingers == g:fingers(), name)
end

-- The command: table, picture and JSON, exit 0.
local stdout = H.expect_run(0, "0 error(s), 0 warning(s)", "gripper", "check", "robotiq_2f_85-urdf", "--out", out)
for _, part in ipairs({ "W(j) mm", "stroke", "centre", "symmetry", "finger 2" }) do
  H.expect(stdout:find(part, 1, true), "report lacks " .. part .. "\n" .. stdout)
end
local pic = xg.image.load(out .. "/robotiq_2f_85-urdf-check.png")
H.expect(pic:width() >= 600 and pic:height() > 600, "check picture")
local doc = xg.json.read(out .. "/robotiq_2f_85-urdf-check.json")
H.expect(doc.fingers == 2 and #doc.gap_mm == 12 and doc.errors == 0, "check json")

-- Broken sidecars built from the franka and robotiq_2f_85 URDFs.
local function sidecar(name, fields)
  local lines = { "return {", ('  name = "%s", source = "test",'):format(name) }
  for _, f in ipairs(fields) do lines[#lines + 1] = "  " .. f .. "," end
  lines[#lines + 1] = "}"
  local path = out .. "/" .. name .. ".lua"
  H.write(path, table.concat(lines, "\n") .. "\n")
  return path
end
local franka = ('urdf = "%s/franka/model.urdf"'):format(shared)
local axes = "approach = { 0, 0, 1 }, closing_axis = { 0, 1, 0 }"
local good = sidecar("franka-good", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 2.5, w_max_mm = 80", "fingers = 2" })
H.expect_run(0, "0 error(s), 0 warning(s)", "gripper", "check", good)

local cases = {
  -- { file, exit code of check, needle (field and words), exit of a load in another command }
  { sidecar("swapped", { franka, "joints = { panda_finger_joint1 = { open = 0.0, closed = 0.04 } }", axes, "w_min_mm = 0, w_max_mm = 80" }),
    1, "joints: ", "open and closed swapped" },
  { sidecar("approach", { ('urdf = "%s/robotiq_2f_85/model.urdf"'):format(shared), "joints = { finger_joint = { open = 0.0, closed = 0.8 } }",
      "approach = { 0, 0, -1 }, closing_axis = { 0, 1, 0 }", "w_min_mm = 1.5, w_max_mm = 85" }),
    1, "joints: ", "does not" },
  { sidecar("count", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 2.5, w_max_mm = 80", "fingers = 3" }),
    1, "fingers: declares 3 fingers, measured 2" },
  { sidecar("wide", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 2.5, w_max_mm = 120" }),
    0, "w_max_mm: declares W = 2.5-120.0 mm" },
  { sidecar("offcentre", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 2.5, w_max_mm = 80", "centre_mm = { 0, 9, 0 }" }),
    0, "centre_mm: the fingers close on" },
}
for _, c in ipairs(cases) do
  local file, code, needle, words = c[1], c[2], c[3], c[4]
  local o = H.expect_run(code, needle, "gripper", "check", file, "--out", out)
  if words then H.expect(o:find(words, 1, true), file .. ": lacks " .. words .. "\n" .. o) end
  -- Loading it anywhere else: errors refuse it (exit 1, the file and field named, no
  -- traceback); warnings are printed and the command goes on; --strict refuses them.
  local rc, so, se = H.run("atlas", "--gripper", file, "--out", out .. "/atlas")
  local all = so .. se
  if code == 1 then
    H.expect(rc == 1 and all:find(file, 1, true) and all:find(needle, 1, true), all)
  else
    H.expect(rc == 0 and se:find("warning: ", 1, true) and se:find(needle, 1, true), all)
    H.expect_run(1, needle, "atlas", "--gripper", file, "--out", out .. "/atlas", "--strict")
    H.expect_run(1, "--strict", "gripper", "check", file, "--strict")
  end
  H.expect(not all:find("stack traceback", 1, true), "traceback for a user mistake:\n" .. all)
end

-- A mimic joint named as the closing joint, and a bad `fingers` / `widths` value.
local mimic = sidecar("mimic", { franka, "joints = { panda_finger_joint2 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 0, w_max_mm = 80" })
H.expect_run(1, "joints.panda_finger_joint2 is a mimic joint", "gripper", "check", mimic)
H.expect_run(1, "fingers must be a whole number", "gripper", "check",
  sidecar("badcount", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 0, w_max_mm = 80", "fingers = 2.5" }))
H.expect_run(1, 'widths must be "measured" or "joints"', "gripper", "check",
  sidecar("badwidths", { franka, "joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } }", axes, "w_min_mm = 0, w_max_mm = 80", 'widths = "linear"' }))

-- Usage.
H.expect_run(2, "give one gripper", "gripper", "check")
H.expect_run(2, "unknown subcommand", "gripper", "inspect", "wsg50")
H.expect_run(0, "usage: xgrasp gripper check", "gripper", "check", "--help")
print("gripper check: ok")
