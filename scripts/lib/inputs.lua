-- inputs: the scene a command works on, from a scene folder, RGB-D images with camera intrinsics,
-- or a point cloud, with the option specs every such command shares.
--
--   local inputs = require("inputs")
--   local opt = cli.parse({ ..., options = inputs.with({ ...own options... }) }, argv)
--   local scene = inputs.scene(opt, "viz heatmap", { size_px = 224, res_mm = 1.5 })
local cli = require("cli")
local M = {}

M.options = {
  { "scene", arg = "DIR", help = "scene folder (from xgrasp scene or a dataset)" },
  { "rgb", arg = "FILE", help = "colour image (optional with --depth)" },
  { "depth", arg = "FILE", help = "depth image: 16-bit PNG (x depth_scale) or float TIFF (metres)" },
  { "intrinsics", arg = "FILE", help = "camera JSON: fx, fy, cx, cy, width, height, depth_scale[, world_from_camera]" },
  { "camera", arg = "FILE", help = "same as --intrinsics" },
  { "cloud", arg = "FILE", help = "point cloud (PCD or PLY) in a camera frame" },
}

M.usage = "(--scene DIR | --rgb F --depth F --intrinsics F.json | --cloud F.pcd)"

-- The input options followed by `own`.
function M.with(own)
  local all = {}
  for _, o in ipairs(M.options) do all[#all + 1] = o end
  for _, o in ipairs(own) do all[#all + 1] = o end
  return all
end

-- The canonical scene from whichever input `opt` names (exactly one), reprojected at `view`
-- ({size_px, res_mm}) for camera inputs. Fails with a usage error naming `command`.
function M.scene(opt, command, view)
  local camera_file = opt.intrinsics or opt.camera
  local sources = (opt.scene and 1 or 0) + (opt.depth and 1 or 0) + (opt.cloud and 1 or 0)
  if sources ~= 1 then
    cli.fail(command, "give exactly one input: --scene, --depth (with --intrinsics) or --cloud")
  end
  if (opt.depth and not camera_file) or (camera_file and not opt.depth) then
    cli.fail(command, "--depth and --intrinsics go together")
  end
  if opt.scene then return xg.scene.load(opt.scene) end
  local v = { size_px = view.size_px, res_mm = view.res_mm }
  if opt.depth then
    v.rgb, v.depth, v.camera = opt.rgb, opt.depth, camera_file
    return xg.scene.from_rgbd(v)
  end
  return xg.cloud.load(opt.cloud):to_scene(v)
end

-- "U,V" as two integers, or fails naming `command`.
function M.point(text, command)
  local u, v = tostring(text):match("^%s*(%-?%d+)%s*,%s*(%-?%d+)%s*$")
  if not u then cli.fail(command, ("--point must be U,V in scene pixels, got '%s'"):format(tostring(text))) end
  return tonumber(u), tonumber(v)
end

-- Loads the model (`opt.model`), the scene from the inputs and the gripper (`opt.gripper`) with
-- its atlas at the model's resolution: {model, meta, scene, gripper, atlas}.
function M.model_scene_gripper(opt, command)
  local models = require("models")
  local model = xg.model.load(models.resolve(opt.model))
  local meta = model:meta()
  if not meta.trained then cli.fail(command, "model '" .. opt.model .. "' has no prototype (never trained)") end
  local scene = M.scene(opt, command, { size_px = meta.scene_px, res_mm = meta.mm_per_px })
  local gripper = xg.gripper.load(opt.gripper)
  return { model = model, meta = meta, scene = scene, gripper = gripper,
           atlas = gripper:atlas({ res_mm = meta.mm_per_px }) }
end

-- The output file `opt.out` must end in .png: fails naming `command` otherwise.
function M.png_out(opt, command)
  if not tostring(opt.out):lower():match("%.png$") then
    cli.fail(command, ("--out must name a .png file, got '%s'"):format(tostring(opt.out)))
  end
  return opt.out
end

return M
