-- Make a canonical top-down scene folder from a synthetic render, RGB-D files, a point cloud, Jacquard or Cornell
local cli = require("cli")

local opt = cli.parse({
  command = "scene",
  usage = "--out DIR (--synthetic [--seed S] [--split train|test] | --rgb F --depth F --camera F.json |\n" ..
    "        --cloud F.pcd|F.ply | --jacquard PREFIX | --cornell pcdNNNN.txt) [--size-px 224] [--res-mm 1.5]",
  summary = "Writes the canonical scene (rgb.png, height.tiff, valid.png, [objects.png], scene.json) that\n" ..
    "every model and rule works on, plus preview.png (RGB | height | objects or segmentation).\n" ..
    "Camera inputs are reprojected through PCL: with the camera JSON's world_from_camera, or\n" ..
    "through the fitted support plane.",
  options = {
    { "out", arg = "DIR", help = "scene folder to write", required = true },
    { "synthetic", help = "render a synthetic scene", flag = true },
    { "seed", arg = "S", help = "synthetic scene seed", default = 0, type = "integer", min = 0 },
    { "split", arg = "NAME", help = "synthetic object set: train or test", default = "test" },
    { "max-objects", arg = "N", help = "synthetic: objects at most", default = 3, type = "integer", min = 1, max = 20 },
    { "rgb", arg = "FILE", help = "colour image (optional with --depth)" },
    { "depth", arg = "FILE", help = "depth image: 16-bit PNG (x depth_scale) or float TIFF (metres)" },
    { "camera", arg = "FILE", help = "camera JSON: fx, fy, cx, cy, width, height, depth_scale[, world_from_camera]" },
    { "cloud", arg = "FILE", help = "point cloud (PCD or PLY) in a camera frame" },
    { "jacquard", arg = "PREFIX", help = "Jacquard scene prefix (.../0_abc) or its folder" },
    { "cornell", arg = "FILE", help = "Cornell pcdNNNN.txt" },
    { "size-px", arg = "PX", help = "scene size", default = 224, type = "integer", min = 16, max = 2048 },
    { "res-mm", arg = "MM", help = "scene resolution", default = 1.5, type = "number", min = 0.1, max = 50 },
  },
}, arg)

local sources = 0
for _, k in ipairs({ "synthetic", "depth", "cloud", "jacquard", "cornell" }) do
  if opt[k] then sources = sources + 1 end
end
if sources ~= 1 then cli.fail("scene", "give exactly one input: --synthetic, --depth, --cloud, --jacquard or --cornell") end
if (opt.depth and not opt.camera) or (opt.camera and not opt.depth) then cli.fail("scene", "--depth and --camera go together") end

local view = { size_px = opt.size_px, res_mm = opt.res_mm }
local scene, labels, grasps
if opt.synthetic then
  if opt.split ~= "train" and opt.split ~= "test" then cli.fail("scene", "--split must be train or test") end
  scene = xg.scene.synthetic({ seed = opt.seed, split = opt.split, max_objects = opt.max_objects,
    size_px = opt.size_px, res_mm = opt.res_mm })
elseif opt.depth then
  view.rgb, view.depth, view.camera = opt.rgb, opt.depth, opt.camera
  scene, labels = xg.scene.from_rgbd(view)
elseif opt.cloud then
  scene, labels = xg.cloud.load(opt.cloud):to_scene(view)
elseif opt.jacquard then
  scene, grasps = xg.scene.jacquard(opt.jacquard, view)
else
  scene, grasps = xg.scene.cornell(opt.cornell, view)
end

scene:save(opt.out)
local objects = scene:objects()
local preview = { scene:rgb(), scene:height_image() }
if #objects > 0 then preview[3] = scene:mask()
elseif labels then preview[3] = labels end
xg.image.hconcat(preview):save(opt.out .. "/preview.png")
print(("scene     %s: %d x %d px at %.2f mm/px, source %s"):format(opt.out, scene:width(), scene:height(),
  scene:mm_per_px(), scene:source()))
for _, o in ipairs(objects) do
  print(("object    %d %s (%s), %d px"):format(o.label, o.family, o.complex and "complex" or "simple", o.pixels))
end
if labels then print(("segments  %d objects found above the table"):format(math.floor(labels:max()))) end
if grasps then print(("grasps    %d from the source"):format(#grasps)) end
print("preview   " .. opt.out .. "/preview.png")
