-- Predict a grasp for a gripper on a scene, RGB-D images or a point cloud; write grasp.json and overlay.png
local cli = require("cli")
local models = require("models")
local inputs = require("inputs")

local opt = cli.parse({
  command = "predict",
  usage = "(--scene DIR | --rgb F --depth F --intrinsics F.json | --cloud F.pcd) --gripper NAME|PATH\n" ..
    "        [--model DIR] [--top-k 5] [--points 1] --out DIR",
  summary = "Runs the Grasp Point Predictor (heatmap -> grasp point) and the Angle-Width Predictor (all 864\n" ..
    "actions embedded, the one nearest the success prototype chosen) for one gripper. Camera inputs\n" ..
    "are reprojected into the canonical top-down scene first. Writes grasp.json (point, angle,\n" ..
    "width, score, timings, top-k candidates, the pose in the scene frame and, for RGB-D input, in\n" ..
    "the camera frame), overlay.png (the action's mask red and path blue | the heatmap) and\n" ..
    "scene/ (the scene the model saw).",
  options = inputs.with({
    { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
    { "model", arg = "DIR", help = "model folder", default = models.default },
    { "top-k", arg = "K", help = "candidates listed in grasp.json", default = 5, type = "integer", min = 1, max = 864 },
    { "width-margin", arg = "STEPS", help = "width steps added to the action nearest the prototype", default = 3, type = "integer", min = 0, max = 11 },
    { "pick", arg = "RULE", help = "window (the angle whose neighbourhood is nearest the prototype) or nearest (the nearest action's angle)", default = "window", choices = { "window", "nearest" } },
    { "angle-window", arg = "STEPS", help = "pick window: angle steps (5°) either side scored with the pick", default = 1, type = "integer", min = 0, max = 35 },
    { "points", arg = "N", help = "GPP peaks the AWP looks at (each about 4 ms)", default = 1, type = "integer", min = 1, max = 64 },
    { "out", arg = "DIR", help = "output folder (created)", required = true },
  }),
  epilog = "Shipped grippers: " .. table.concat(xg.gripper.list(), ", "),
}, arg)

local model = xg.model.load(models.resolve(opt.model))
local meta = model:meta()
if not meta.trained then cli.fail("predict", "model '" .. opt.model .. "' has no prototype (never trained)") end
local scene = inputs.scene(opt, "predict", { size_px = meta.scene_px, res_mm = meta.mm_per_px })

local gripper = xg.gripper.load(opt.gripper)
local atlas = gripper:atlas({ res_mm = meta.mm_per_px })
model:predict(scene, atlas, { top_k = 1 })  -- warm-up: first-call allocations are not the model's speed
local grasp, heat = model:predict(scene, atlas, { top_k = opt.top_k, points = opt.points,
  width_margin = opt.width_margin, pick = opt.pick, angle_window = opt.angle_window })
grasp.model = models.resolve(opt.model)
grasp.mm_per_px = meta.mm_per_px
grasp.scene = scene:name()
grasp.fingers = gripper:fingers()
grasp.width_margin = opt.width_margin
grasp.pick = opt.pick

xg.fs.mkdir(opt.out)
scene:save(opt.out .. "/scene")
local caption = ("%s  (%d, %d)  %.0f deg  %.1f mm  score %.2f  %.1f ms"):format(grasp.gripper,
  grasp.point_px[1], grasp.point_px[2], grasp.angle_deg, grasp.width_mm, grasp.score, grasp.timing_ms.total)
local others = {}
for k = 2, #grasp.candidates do others[#others + 1] = grasp.candidates[k] end
xg.viz.grasp_overlay(scene, atlas, grasp, heat, { caption = caption, others = others }):save(opt.out .. "/overlay.png")
xg.json.write(opt.out .. "/grasp.json", grasp)

print(("grasp     %s: point (%d, %d) px, angle %.0f deg, width %.1f mm (index %d), score %.3f"):format(
  grasp.gripper, grasp.point_px[1], grasp.point_px[2], grasp.angle_deg, grasp.width_mm, grasp.width_index, grasp.score))
print(("timing    gpp %.1f ms + awp %.1f ms = %.1f ms"):format(grasp.timing_ms.gpp, grasp.timing_ms.awp, grasp.timing_ms.total))
if grasp.pose_camera then
  local p = grasp.pose_camera.position_m
  print(("camera    position (%.3f, %.3f, %.3f) m"):format(p[1], p[2], p[3]))
end
print("wrote     " .. opt.out .. "/grasp.json, overlay.png, scene/")
