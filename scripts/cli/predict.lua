-- Predict a grasp for a gripper on a scene, RGB-D images or a point cloud; write grasp.json and overlay.png
local t_start = xg.time.now()
local cli = require("cli")
local inputs = require("inputs")

local predictors = require("predictors")

local opt = cli.parse({
  command = "predict",
  usage = "(--scene DIR | --rgb F --depth F --intrinsics F.json | --view rgb=F,depth=F,camera=F.json [--view ...]\n" ..
    "         | --cloud F.pcd | --mesh F --units U | --synthetic [--synthetic-seed S])\n" ..
    "        [--workspace auto|square | --workspace-mm W,H [--centre-mm X,Y]] --gripper NAME|PATH\n" ..
    "        [--method search|awp] [--model DIR] [--top-k 5] --out DIR",
  summary = "Predicts grasps for one gripper. The default method, search, runs the scene network once\n" ..
    "(which pixels are object, which object they belong to, where grasps are likely) and then the\n" ..
    "exact decision rule with the gripper's own atlas for all 864 actions at points on the predicted\n" ..
    "objects, with a safety clearance, and picks the most robust feasible action. --method awp runs\n" ..
    "the paper's Grasp Point Predictor + Angle-Width Predictor instead. Camera inputs are\n" ..
    "reprojected into the canonical top-down scene first; --mesh FILE (repeatable) puts your own\n" ..
    "objects on a rendered table (--units mm|cm|m, --pose N, --mesh-seed S). For camera input the scene\n" ..
    "covers the measured support region at 1.5 mm/px (--workspace auto, the default: a table's seen\n" ..
    "part, a bin's floor; the 224 px square where none can be fitted, with a warning); --workspace\n" ..
    "square keeps the 224 x 224 px square, --workspace-mm W,H asks for a size (search only: awp needs\n" ..
    "the 224 px square, and is its default); --view\n" ..
    "(repeatable) fuses several posed cameras into one scene. Writes grasp.json (feasible, point, angle,\n" ..
    "width, score, timings, top-k distinct candidates, the pose in the scene frame and, for RGB-D\n" ..
    "input, in the camera frame), overlay.png (the action's mask red and path blue | the prior or\n" ..
    "heatmap) and scene/ (the scene the predictor saw). search checks the learned objects against the\n" ..
    "measured heights: grasp.json's agreement (IoU) and geometry_fallback say whether it searched on the\n" ..
    "height segmentation instead (then with a warning, the score multiplied by the agreement, and the\n" ..
    "confidence the height segmentation's own calibration, docs/search.md).\n" ..
    "Pixels the camera did not measure are never grasped. When no action of the gripper passes on the\n" ..
    "predicted objects (or the scene is empty) grasp.json says \"feasible\": false and the exit\n" ..
    "status is 3.\n" ..
    "--frames DIR predicts on every sub-folder of DIR in one process (the model, the atlas and the\n" ..
    "plugins load once): a camera frame (depth.png or depth.tiff, camera.json, optional rgb.png; as\n" ..
    "eval --real reads it, its ground truth unused) or a scene folder (scene.json). --frames - reads one\n" ..
    "such folder per line from standard input and prints a line per frame as it goes. Each frame's\n" ..
    "grasp.json and overlay.png go to OUT/NAME/ (NAME: the frame folder's name) as soon as it is done,\n" ..
    "then OUT/summary.json; a bad frame is reported by name and skipped. Exit status: 2 if any frame\n" ..
    "could not be read, else 3 if any had no feasible grasp, else 0.",
  options = inputs.with(predictors.with({
    { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
    { "top-k", arg = "K", help = "distinct candidates listed in grasp.json", default = 5, type = "integer", min = 1, max = 864 },
    { "out", arg = "DIR", help = "output folder (created)", required = true },
    { "frames", arg = "DIR|-", help = "many frames in one process: every frame folder under DIR, or one folder per line on standard input (-)" },
    { "save-scenes", help = "with --frames: write each frame's scene/ too (one frame always does)", flag = true },
  }), { workspace = true }),
  epilog = "Shipped grippers: " .. table.concat(xg.gripper.list(), ", ") ..
    "\nExit status: 0 a grasp, 2 a usage or input error, 3 no feasible grasp.",
}, arg)

local method = opt.method or predictors.default_method
if opt.frames and (opt.scene or opt.depth or opt.rgb or opt.intrinsics or opt.camera or opt.cloud or opt.mesh or
    opt.synthetic or opt.view) then
  cli.fail("predict", "--frames reads its frames itself: leave out --scene, --rgb, --depth, --intrinsics, --view, --cloud, --mesh and --synthetic")
end
if opt.save_scenes and not opt.frames then cli.fail("predict", "--save-scenes goes with --frames") end
-- Camera input: the whole measured workspace for the search; awp's model takes the 224 px square.
if opt.depth or opt.cloud or opt.view or opt.frames then
  inputs.default_workspace(opt, method == "awp" and "square" or "auto")
end

-- LibTorch's start-up (0.6 s) would be most of a one-frame process and more than half of a
-- hundred frames' (docs/results/robot-loop/), so the scene network runs in OpenCV's DNN module
-- where the model has its folded weights; --runtime torch is 3 ms a frame faster after that.
local predictor = predictors.load(opt, "auto")
local res_mm = predictor:mm_per_px()

-- Why `scene` cannot be predicted on with these settings, or nil.
local function refusal(scene)
  if method == "awp" and (scene:width() ~= 224 or scene:height() ~= 224) then
    return ("--method awp needs a 224 x 224 px scene (its model's input), the workspace gives %d x %d px: " ..
      "use --workspace square, or --method search"):format(scene:width(), scene:height())
  end
  if method == "truth" and #scene:objects() == 0 then
    return "--method truth needs a scene with ground-truth object masks"
  end
end

-- A scene with nothing on the table is an error of the input, not a grasp at a corner.
local function has_object_pixel(s, min_mm)
  return (s:max_height_mm() or 0) > min_mm
end

local calibration_fit = false  -- loaded on the first feasible search grasp (nil: none)
local function confidence(grasp)
  -- The estimated chance of success: the score through the model's calibration (search only;
  -- calibration.search_confidence says how a geometry fallback reads it).
  local cal = require("calibration")
  if calibration_fit == false then calibration_fit = cal.load(predictors.model_dir("search", opt.model)) end
  local fit = calibration_fit
  if not fit then return nil end
  return cal.search_confidence(fit, grasp)
end

local gripper, atlas

local options_warm = predictors.options(opt, { top_k = 1 })
local options = predictors.options(opt, { top_k = opt.top_k })
local settings = predictors.settings(opt)

-- Predicts on `scene` and writes out/grasp.json, out/overlay.png and (with `save_scene`)
-- out/scene/. `warm`: one prediction first, so the recorded timings are warm (first-call
-- allocations done). Returns the exit status (0 a grasp, 3 none feasible) and the grasp table.
local function predict_scene(scene, out, save_scene, warm, views)
  -- What grasp.json records of the input: the workspace and, for --view, the cameras.
  local function record_input(t)
    t.workspace = scene:workspace()
    if views and #views > 0 then t.views = views end
    return t
  end
  if not has_object_pixel(scene, 2) then
    xg.fs.mkdir(out)
    if save_scene then scene:save(out .. "/scene") end
    local message = "the scene has no object pixels (nothing stands more than 2 mm above the table)" ..
      (opt.mesh and ": check --units and --mesh-scale" or "")
    local grasp = record_input({ feasible = false, gripper = gripper:name(), message = message, scene = scene:name() })
    xg.json.write(out .. "/grasp.json", grasp)
    return 3, grasp
  end
  if warm then predictor:predict(scene, atlas, options_warm) end
  local grasp, heat = predictor:predict(scene, atlas, options)
  grasp.settings = settings
  if grasp.feasible and method == "search" then
    grasp.confidence = confidence(grasp)
    -- grasp.lift_confidence: the search's own, from the model's hold.json (core/search/lift_head.h).
  end
  grasp.mm_per_px = res_mm
  grasp.scene = scene:name()
  grasp.fingers = gripper:fingers()
  record_input(grasp)
  -- Geometry is the anchor: when the scene network's objects disagree with the measured heights the
  -- search ran on the height segmentation instead: the scores carry the agreement, the confidence
  -- is the segmentation's own calibration. grasp.json records both fields either way (search).
  if grasp.geometry_fallback then
    grasp.warning = ("the scene network's objects disagree with the measured heights (agreement %.2f, " ..
      "below the threshold): searched on the height segmentation instead, score multiplied by %.2f, " ..
      "confidence from the height segmentation's calibration"):format(grasp.agreement, grasp.agreement)
  end
  xg.fs.mkdir(out)
  if save_scene then scene:save(out .. "/scene") end
  if not grasp.feasible then
    grasp.message = ("no action of %s passes the decision rule on the %d object(s) found in the scene"):format(
      grasp.gripper, grasp.instances)
    xg.json.write(out .. "/grasp.json", grasp)
    return 3, grasp
  end
  local caption = ("%s  (%d, %d)  %.0f deg  %.1f mm  score %.2f  %.1f ms"):format(grasp.gripper,
    grasp.point_px[1], grasp.point_px[2], grasp.angle_deg, grasp.width_mm, grasp.score, grasp.timing_ms.total)
  local others = {}
  for k = 2, #grasp.candidates do others[#others + 1] = grasp.candidates[k] end
  xg.viz.grasp_overlay(scene, atlas, grasp, heat, { caption = caption, others = others }):save(out .. "/overlay.png")
  xg.json.write(out .. "/grasp.json", grasp)
  return 0, grasp
end

if opt.frames then
  require("predict_frames").run({ opt = opt, t_start = t_start, res_mm = res_mm, refusal = refusal,
    predict_scene = predict_scene, load_gripper = function()
      gripper = xg.gripper.load(opt.gripper)
      atlas = gripper:atlas({ res_mm = res_mm })
      return gripper
    end })
  return
end

local scene = inputs.scene(opt, "predict", { size_px = 224, res_mm = res_mm })
local refused = refusal(scene)
if refused then cli.fail("predict", refused) end
gripper = xg.gripper.load(opt.gripper)
atlas = gripper:atlas({ res_mm = res_mm })

local status, grasp = predict_scene(scene, opt.out, true, true, inputs.views(opt, "predict"))
if grasp.warning then io.stderr:write("xgrasp predict: warning: " .. grasp.warning .. "\n") end
if status == 3 then
  io.stderr:write("xgrasp predict: " .. grasp.message .. "\n")
  if grasp.instances then  -- the search ran (an empty scene has no instance count)
    print("wrote     " .. opt.out .. "/grasp.json (feasible: false), scene/")
  end
  xg.exit(3)
end

print(("grasp     %s (%s): point (%d, %d) px, angle %.0f deg, width %.1f mm (index %d), score %.3f%s"):format(
  grasp.gripper, grasp.method, grasp.point_px[1], grasp.point_px[2], grasp.angle_deg, grasp.width_mm,
  grasp.width_index, grasp.score, (grasp.confidence and (", confidence %.2f"):format(grasp.confidence) or "") ..
  (grasp.lift_confidence and (", lift confidence %.2f"):format(grasp.lift_confidence) or "")))
if grasp.clearance_dropped then
  print(("note      no action passes with the safety clearance (--grow-px %d, --shrink-px %d); this one passes on the objects as predicted, with less margin"):format(
    grasp.settings.grow_px, grasp.settings.shrink_px))
end
print(("timing    scene %.1f ms + gripper %.1f ms = %.1f ms"):format(grasp.timing_ms.scene, grasp.timing_ms.gripper,
  grasp.timing_ms.total))
if grasp.pose_camera then
  local p = grasp.pose_camera.position_m
  print(("camera    position (%.3f, %.3f, %.3f) m"):format(p[1], p[2], p[3]))
end
print("wrote     " .. opt.out .. "/grasp.json, overlay.png, scene/")
