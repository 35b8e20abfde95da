-- Try a grasp in MuJoCo physics: does it lift the object? Prints the outcome, writes a JSON result
local cli = require("cli")
local inputs = require("inputs")

local opt = cli.parse({
  command = "sim",
  usage = "(--scene DIR | --mesh FILE --units U) --grasp grasp.json [--gripper NAME|PATH] [--out RESULT.json] [--frames DIR]\n" ..
    "        [--force-n 40] [--density 500] [--friction 1] [--mjcf FILE.xml]",
  summary = "Runs one physics trial (MuJoCo) of a planar grasp as `xgrasp predict` writes it (point_px,\n" ..
    "angle, width): the objects of the synthetic scene are rebuilt from the scene folder, the\n" ..
    "gripper's fingers become force-controlled pads on their closing law; the hand descends to\n" ..
    "the grasp height, closes, lifts 10 cm, holds 1 s and shakes. Success: the object is lifted\n" ..
    "at least 5 cm and still held at the end. Writes the result as JSON (default: sim.json next\n" ..
    "to the grasp file) and, with --frames, a PNG per phase. Exit 0 whatever the outcome; 1 when\n" ..
    "the trial cannot run (e.g. a scene that is not synthetic, a grasp outside the scene).",
  options = inputs.with_meshes({
    { "scene", arg = "DIR", help = "scene folder (a synthetic scene: xgrasp scene --synthetic, or predict's --out DIR/scene)" },
    { "grasp", arg = "FILE", help = "grasp JSON (xgrasp predict's grasp.json)", required = true },
    { "gripper", arg = "NAME|PATH", help = "gripper (default: the one named in the grasp file)" },
    { "out", arg = "FILE", help = "result JSON (default: sim.json beside the grasp file)" },
    { "frames", arg = "DIR", help = "write frame_NN_PHASE.png renders of the trial here" },
    { "frame-interval-s", arg = "S", help = "also a frame every S seconds of simulated time", default = 0, type = "number", min = 0, max = 10 },
    { "force-n", arg = "N", help = "closing force of each finger", default = 40, type = "number", min = 0.1, max = 10000 },
    { "density", arg = "KG_M3", help = "object density", default = 500, type = "number", min = 1, max = 100000 },
    { "friction", arg = "MU", help = "pad friction coefficient", default = 1, type = "number", min = 0.01, max = 10 },
    { "mjcf", arg = "FILE", help = "also write the MuJoCo model (MJCF XML) of the trial" },
  }),
}, arg)

local function fail(message)
  io.stderr:write("xgrasp sim: " .. tostring(message) .. "\n")
  xg.exit(1)
end

local ok, grasp = pcall(xg.json.read, opt.grasp)
if not ok then fail(grasp) end
if type(grasp) ~= "table" then fail(opt.grasp .. " does not hold a grasp object") end
if grasp.mm_per_px ~= nil and not (type(grasp.mm_per_px) == "number" and grasp.mm_per_px > 0) then
  fail(opt.grasp .. ": mm_per_px must be a number > 0, got " .. tostring(grasp.mm_per_px))
end
local gripper_name = opt.gripper or grasp.gripper
if not gripper_name then fail("--gripper is needed: " .. opt.grasp .. " names no gripper") end
local gripper
ok, gripper = pcall(xg.gripper.load, gripper_name)
if not ok then fail(gripper) end
if (opt.scene and 1 or 0) + (opt.mesh and 1 or 0) ~= 1 then
  cli.fail("sim", "give exactly one of --scene DIR and --mesh FILE")
end
local scene, world
if opt.mesh then
  local objects = inputs.mesh_objects(opt, "sim")
  ok, world = pcall(xg.sim.synthetic, inputs.mesh_scene_options(opt, objects, {
    size_px = 224, res_mm = grasp.mm_per_px or 1.5 }))
  if not ok then fail(world) end
  scene = world:scene()
else
  ok, scene = pcall(xg.scene.load, opt.scene)
  if not ok then fail(scene) end
  ok, world = pcall(xg.sim.world, scene)
  if not ok then fail(world) end
end
if grasp.mm_per_px and math.abs(grasp.mm_per_px - scene:mm_per_px()) > 1e-6 then
  fail(("%s: mm_per_px %g does not match the scene's %g"):format(opt.grasp, grasp.mm_per_px, scene:mm_per_px()))
end

local opts = { finger_force_n = opt.force_n, density_kg_m3 = opt.density, friction = opt.friction,
  frames = opt.frames ~= nil, frame_interval_s = opt.frame_interval_s }
if opt.mjcf then
  local okm, xml = pcall(xg.sim.mjcf, world, gripper, grasp, opts)
  if not okm then fail(xml) end
  local okw, err = pcall(cli.write_text, opt.mjcf, xml)
  if not okw then fail(err) end
end
local r
ok, r = pcall(xg.sim.trial, world, gripper, grasp, opts)
if not ok then fail(r) end

local out = opt.out or ((opt.grasp:match("^(.*)/[^/]*$") or ".") .. "/sim.json")
local frames = r.frames
local labels = r.frame_labels
r.frames, r.frame_labels = nil, nil
local written = {}
if opt.frames and frames then
  xg.fs.mkdir(opt.frames)
  for k, img in ipairs(frames) do
    local name = ("%s/frame_%02d_%s.png"):format(opt.frames, k, (labels[k]:gsub("[^%w%.]", "_")))
    img:save(name)
    written[#written + 1] = name
  end
end
local report = {
  format = "xgrasp-sim", scene = opt.scene, grasp_file = opt.grasp, gripper = gripper:name(),
  grasp = { point_px = grasp.point_px, angle_deg = grasp.angle_deg, angle_index = grasp.angle_index,
    width_mm = grasp.width_mm, width_index = grasp.width_index },
  options = { finger_force_n = opt.force_n, density_kg_m3 = opt.density, friction = opt.friction },
  result = r, frames = written,
}
xg.json.write(out, report)
print(("outcome   %s: %s"):format(r.success and "success" or "failure", r.outcome))
print(("object    label %d, rested at %.1f mm, ends at %.1f mm (lift %.1f mm, %.1f mm after the hold)"):format(
  r.target_label, r.rest_height_m * 1000, r.object_height_m * 1000, r.lift_m * 1000, r.held_lift_m * 1000))
print(("contacts  %d points, %d of %d fingers after closing; %d points at the end"):format(r.contacts,
  r.fingers_touching, gripper:fingers(), r.contacts_end))
print(("grasp     fingertips at %.1f mm%s"):format(r.grasp_height_m * 1000,
  r.descent_blocked and " (the descent stopped on an object)" or ""))
print(("time      %.2f s simulated in %d steps, %.1f ms build + %.1f ms run"):format(r.sim_time_s, r.steps,
  r.build_ms, r.run_ms))
if #written > 0 then print(("frames    %d in %s"):format(#written, opt.frames)) end
print("wrote     " .. out)
