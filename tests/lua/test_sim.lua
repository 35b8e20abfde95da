-- Physics trials from Lua (xg.sim) and the `xgrasp sim` command, with their error paths.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

local function raises(needle, f, ...)
  local ok, err = pcall(f, ...)
  H.expect(not ok, "expected an error mentioning " .. needle)
  H.expect(tostring(err):find(needle, 1, true), ("error %q lacks %q"):format(tostring(err), needle))
end

-- A synthetic world and the rule's reference grasp for a parallel gripper: the trial lifts the
-- object, and a grasp moved far off every object fails without touching anything.
local world = xg.sim.synthetic({ split = "test", seed = 3001 })
local scene = world:scene()
local objects = world:objects()
H.expect(#objects >= 1 and objects[1].label == 1 and objects[1].volume_cm3 > 0, "world:objects()")
local gripper = xg.gripper.load("wsg50")
local rule = xg.label.rule(gripper:atlas({ res_mm = scene:mm_per_px() }))
local grasp = xg.sim.rule_grasp(rule, world)
H.expect(grasp.feasible_actions > 0, "the rule finds a feasible grasp on the first object")
local r = xg.sim.trial(world, gripper, grasp)
H.expect(r.success and r.outcome == "held", "the reference grasp lifts it: " .. r.outcome)
H.expect(r.lift_m > 0.05 and r.object_height_m > r.rest_height_m, "lifted at least 5 cm")
H.expect(r.contacts >= 2 and r.fingers_touching == 2, "both jaws touch it")
H.expect(r.frames == nil, "no frames unless asked")

-- The same trial again gives the same numbers; in parallel too.
local again = xg.sim.trial(world, gripper, grasp)
H.expect(again.object_height_m == r.object_height_m and again.steps == r.steps, "deterministic")
local list = xg.sim.trials({ { world = world, gripper = gripper, grasp = grasp },
  { world = world, gripper = gripper, grasp = { point_px = { -5, 3 }, angle_index = 0, width_index = 11 } },
  { world = world, gripper = gripper, grasp = grasp } }, { threads = 2 })
H.expect(#list == 3, "one result per trial")
H.expect(list[1].object_height_m == r.object_height_m and list[3].steps == r.steps, "parallel = serial")
H.expect(list[2].success == false and list[2].outcome == "error" and
  list[2].error:find("outside the 224 x 224 px scene", 1, true), "a bad trial is counted, the rest run")

-- Frames when asked: Images, one per phase at least.
local f = xg.sim.trial(world, gripper, grasp, { frames = true, frame_width_px = 160, frame_height_px = 120 })
H.expect(#f.frames >= 6 and #f.frames == #f.frame_labels, "frames and their labels")
H.expect(f.frames[1]:width() == 160 and f.frames[1]:height() == 120, "frame size")

-- Error paths name the function and the value.
raises("grasp point (500,", xg.sim.trial, world, gripper, { point_px = { 500, 10 }, angle_deg = 0, width_mm = 50 })
raises("grasp width 150 mm is outside", xg.sim.trial, world, gripper, { point_px = { 100, 100 }, angle_deg = 0, width_mm = 150 })
raises("needs angle_deg or angle_index", xg.sim.trial, world, gripper, { point_px = { 100, 100 }, width_mm = 50 })
raises("SimOptions: timestep_s must be > 0", xg.sim.trial, world, gripper, grasp, { timestep_s = -1 })
-- A scene made from given Objects keeps no generator seeds: it cannot be rebuilt from the folder.
local given = xg.scene.synthetic({ seed = 1, camera = false, objects = { xg.object.procedural("box", 3) } })
raises("is not procedural", xg.sim.world, given)
raises("is not procedural", xg.sim.trial, given, gripper, grasp)

-- xgrasp sim on a saved scene and a grasp file: the scene's objects are rebuilt and the result
-- agrees with the trial in memory.
local sdir = H.work .. "/scene"
local saved = xg.scene.synthetic({ split = "test", seed = 3001, camera = false })
saved:save(sdir)
local gfile = H.work .. "/grasp.json"
xg.json.write(gfile, { gripper = "wsg50", point_px = grasp.point_px, angle_index = grasp.angle_index,
  width_index = grasp.width_index })
local out = H.expect_run(0, "outcome   success: held", "sim", "--scene", sdir, "--grasp", gfile,
  "--frames", H.work .. "/frames", "--mjcf", H.work .. "/trial.xml")
H.expect(out:find("frames    ", 1, true), out)
local report = xg.json.read(H.work .. "/sim.json")
H.expect(report.format == "xgrasp-sim" and report.result.success == true, "sim.json")
H.expect(math.abs(report.result.object_height_m - r.object_height_m) < 1e-9, "same physics as in memory")
H.expect(xg.fs.exists(H.work .. "/frames/frame_01_start.png"), "frames written")
H.expect(xg.fs.exists(H.work .. "/trial.xml"), "MJCF written")

-- CLI errors: a grasp outside the scene, a scene that is not synthetic, a missing grasp file.
xg.json.write(H.work .. "/far.json", { gripper = "wsg50", point_px = { 900, 10 }, angle_deg = 0, width_mm = 50 })
H.expect_run(1, "xgrasp sim: run_trial: grasp point (900, 10) px is outside", "sim", "--scene", sdir,
  "--grasp", H.work .. "/far.json")
H.expect_run(1, "xgrasp sim:", "sim", "--scene", sdir, "--grasp", H.work .. "/missing.json")
H.expect_run(2, "--scene", "sim", "--grasp", gfile)
print("test_sim: ok")
