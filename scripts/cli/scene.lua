-- Make a canonical top-down scene folder from a synthetic render, RGB-D files, a point cloud, Jacquard or Cornell
local cli = require("cli")

local opt = cli.parse({
  command = "scene",
  usage = "--out DIR (--synthetic [--seed S] [--split train|test] | --rgb F --depth F --camera F.json |\n" ..
    "        --cloud F.pcd|F.ply | --jacquard PREFIX | --cornell pcdNNNN.txt |\n" ..
    "        --mesh FILE [--mesh FILE ...] --units mm|cm|m [--scale S] [--pose N | --random-poses K])\n" ..
    "        [--size-px 224] [--res-mm 1.5]",
  summary = "Writes the canonical scene (rgb.png, height.tiff, valid.png, [objects.png], scene.json) that\n" ..
    "every model and rule works on, plus preview.png (RGB | height | objects or segmentation).\n" ..
    "Camera inputs are reprojected through PCL: with the camera JSON's world_from_camera, or\n" ..
    "through the fitted support plane. --mesh puts your own objects on the table (each file once,\n" ..
    "resting on a stable face, placed apart by --seed) and renders them with their true masks.",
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
    { "mesh", arg = "FILE", help = "object mesh (OBJ, STL, PLY, OFF, glTF/GLB, DAE, 3DS ...); repeat for several objects", multi = true },
    { "units", arg = "mm|cm|m", help = "the mesh files' unit (required unless the format says it: glTF/GLB, DAE)", choices = { "mm", "cm", "m" } },
    { "scale", arg = "S", help = "extra scale of the meshes on top of --units", default = 1, type = "number", min = 1e-6, max = 1e6 },
    { "pose", arg = "N", help = "rest each mesh on its N-th most likely stable face (0 = most likely; default random)", type = "integer", min = 0, max = 1000 },
    { "random-poses", arg = "K", help = "write K scenes OUT/pose-NN, each with random rest poses (seeds S..S+K-1)", type = "integer", min = 1, max = 1000 },
    { "force", help = "accept meshes smaller than 5 mm or larger than 0.5 m across", flag = true },
    { "size-px", arg = "PX", help = "scene size", default = 224, type = "integer", min = 16, max = 2048 },
    { "res-mm", arg = "MM", help = "scene resolution", default = 1.5, type = "number", min = 0.1, max = 50 },
  },
}, arg)

local sources = 0
for _, k in ipairs({ "synthetic", "depth", "cloud", "jacquard", "cornell", "mesh" }) do
  if opt[k] then sources = sources + 1 end
end
if sources ~= 1 then cli.fail("scene", "give exactly one input: --synthetic, --depth, --cloud, --jacquard, --cornell or --mesh") end
if (opt.pose or opt.random_poses) and not opt.mesh then cli.fail("scene", "--pose and --random-poses go with --mesh") end
if opt.pose and opt.random_poses then cli.fail("scene", "give --pose or --random-poses, not both") end
if (opt.depth and not opt.camera) or (opt.camera and not opt.depth) then cli.fail("scene", "--depth and --camera go together") end

local view = { size_px = opt.size_px, res_mm = opt.res_mm }
local scene, labels, grasps

-- Writes a scene folder and its preview; prints what it holds.
local function write_scene(s, dir)
  s:save(dir)
  local objects = s:objects()
  local preview = { s:rgb(), s:height_image() }
  if #objects > 0 then preview[3] = s:mask()
  elseif labels then preview[3] = labels end
  xg.image.hconcat(preview):save(dir .. "/preview.png")
  print(("scene     %s: %d x %d px at %.2f mm/px, source %s"):format(dir, s:width(), s:height(),
    s:mm_per_px(), s:source()))
  for _, o in ipairs(objects) do
    print(("object    %d %s (%s), %d px"):format(o.label, o.family, o.complex and "complex" or "simple", o.pixels))
  end
  print("preview   " .. dir .. "/preview.png")
end

if opt.mesh then
  local inputs = require("inputs")
  opt.mesh_scale, opt.mesh_seed = opt.scale, opt.seed
  local objects = inputs.mesh_objects(opt, "scene")
  for k, o in ipairs(objects) do
    local x, y, z = o:size_mm()
    print(("mesh      %s: %.1f x %.1f x %.1f mm, %d triangles"):format(opt.mesh[k], x, y, z, o:triangles()))
  end
  local count = opt.random_poses or 1
  for k = 0, count - 1 do
    opt.mesh_seed = opt.seed + k
    local ok, s = pcall(xg.scene.synthetic, inputs.mesh_scene_options(opt, objects, view))
    if not ok then
      io.stderr:write("xgrasp scene: " .. tostring(s) .. "\n")
      xg.exit(1)
    end
    write_scene(s, opt.random_poses and ("%s/pose-%02d"):format(opt.out, k) or opt.out)
  end
  xg.exit(0)
end

if opt.synthetic then
  if opt.split ~= "train" and opt.split ~= "test" then cli.fail("scene", "--split must be train or test") end
  scene = xg.scene.synthetic({ seed = opt.seed, split = opt.split, max_objects = opt.max_objects,
    size_px = opt.size_px, res_mm = opt.res_mm })
elseif opt.depth then
  view.rgb, view.depth, view.camera = opt.rgb, opt.depth, opt.camera
  scene, labels = require("inputs").naming(opt.depth, xg.scene.from_rgbd, view)
elseif opt.cloud then
  local cloud = xg.cloud.load(opt.cloud)
  scene, labels = require("inputs").naming(opt.cloud, cloud.to_scene, cloud, view)
elseif opt.jacquard then
  scene, grasps = xg.scene.jacquard(opt.jacquard, view)
else
  scene, grasps = xg.scene.cornell(opt.cornell, view)
end

write_scene(scene, opt.out)
if labels then print(("segments  %d objects found above the table"):format(math.floor(labels:max()))) end
if grasps then print(("grasps    %d from the source"):format(#grasps)) end
