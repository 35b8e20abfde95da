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
  { "synthetic", help = "a synthetic scene of test objects, rendered for --synthetic-seed (ground truth included)", flag = true },
  { "synthetic-seed", arg = "S", help = "the --synthetic scene's seed", default = 0, type = "integer", min = 0 },
}

-- How much of the world a camera scene covers, and several cameras fused into one scene
-- (commands that take them add these: inputs.with(own, { workspace = true })).
M.workspace_options = {
  { "view", arg = "rgb=F,depth=F,camera=F.json", help = "one camera of several (repeat it): its depth, camera JSON (with world_from_camera) and optional colour; the views are levelled each on its own floor and fused into one scene (the highest surface any camera measured)", multi = true },
  { "workspace", arg = "MODE", help = "auto: fit the scene to the measured support region (the points within 10 mm of the floor, for a bin its floor inside the walls; with several views their union), the default for camera input; square: the 224 px square centred where the camera's axis meets the floor (or on --centre-mm), the default for --method awp", choices = { "auto", "square" } },
  { "workspace-mm", arg = "W,H", help = "the scene covers W x H mm (x by y) at the scene resolution instead of the 224 px square" },
  { "centre-mm", arg = "X,Y", help = "world x, y of the scene centre in mm (default 0,0; not with --workspace auto)" },
}

-- Objects from mesh files, placed on the table and rendered as a synthetic scene.
M.mesh_options = {
  { "mesh", arg = "FILE", help = "object mesh (OBJ, STL, PLY, OFF, glTF/GLB, DAE, 3DS ...); repeat for a cluttered scene", multi = true },
  { "units", arg = "mm|cm|m", help = "the mesh files' length unit (required unless the format says it: glTF/GLB and DAE)", choices = { "mm", "cm", "m" } },
  { "mesh-scale", arg = "S", help = "extra scale of the meshes on top of --units", default = 1, type = "number", min = 1e-6, max = 1e6 },
  { "pose", arg = "N", help = "rest each mesh on its N-th most likely stable face (0 = the most likely; default: a random one)", type = "integer", min = 0, max = 1000 },
  { "mesh-seed", arg = "S", help = "placement and yaw of the meshes", default = 0, type = "integer", min = 0 },
  { "force", help = "accept a mesh smaller than 5 mm or larger than 0.5 m across", flag = true },
}

M.usage = "(--scene DIR | --rgb F --depth F --intrinsics F.json | --cloud F.pcd | --mesh F --units U | --synthetic)"

local unit_m = { mm = 0.001, cm = 0.01, m = 1.0 }
local declared = { gltf = "m", glb = "m", dae = "m" }  -- glTF is metres; assimp applies DAE's <unit>

-- The meshes of opt.mesh as Objects, in metres: units from --units (or the format), sizes
-- checked. Fails naming `command`.
function M.mesh_objects(opt, command)
  local objects = {}
  for _, file in ipairs(opt.mesh) do
    local ext = (file:match("%.([%w]+)$") or ""):lower()
    local units = opt.units or declared[ext]
    if not units then
      cli.fail(command, ("--units mm|cm|m is required for '%s' (a .%s file does not say its unit)"):format(file, ext))
    end
    local scale = unit_m[units] * opt.mesh_scale
    local obj = xg.object.load(file, { scale = scale })
    local x, y, z = obj:size_mm()
    local across = math.max(x, y, z)
    if not opt.force and (across < 5 or across > 500) then
      local function mm_text(v) return v >= 1 and ("%.0f"):format(v) or ("%.2g"):format(v) end
      -- Name the unit that would make it table-top sized.
      local hint = ""
      for _, u in ipairs({ "mm", "cm", "m" }) do
        local mm = across * unit_m[u] / unit_m[units]
        if u ~= units and mm >= 5 and mm <= 500 then
          hint = (" In %s it would be %s mm: is the file in %s?"):format(u, mm_text(mm), u)
          break
        end
      end
      cli.fail(command, ("'%s' is %s mm across at --units %s%s: too %s (objects must be 5 mm to 0.5 m across).%s Pass --force to accept it."):format(
        file, mm_text(across), units, opt.mesh_scale ~= 1 and (" x " .. opt.mesh_scale) or "",
        across < 5 and "small" or "large", hint))
    end
    objects[#objects + 1] = obj
  end
  return objects
end

-- A synthetic scene holding each of opt.mesh once (ground-truth masks included).
function M.mesh_scene(opt, command, view)
  local objects = M.mesh_objects(opt, command)
  local ok, scene = pcall(xg.scene.synthetic, M.mesh_scene_options(opt, objects, view))
  if not ok then cli.fail(command, tostring(scene)) end
  return scene
end

-- The xg.scene.synthetic / xg.sim.synthetic options for the meshes' scene.
function M.mesh_scene_options(opt, objects, view)
  return { objects = objects, each_object_once = true, rest_pose = opt.pose or -1, split = "test",
    seed = opt.mesh_seed or 0, size_px = view.size_px, res_mm = view.res_mm, camera = false }
end

-- `own` followed by the mesh options alone (commands whose scene comes from --scene or --mesh).
function M.with_meshes(own)
  local all = {}
  for _, o in ipairs(own) do all[#all + 1] = o end
  for _, o in ipairs(M.mesh_options) do all[#all + 1] = o end
  return all
end

-- The input options followed by `own`; with.workspace adds the workspace and view options.
function M.with(own, with)
  local all = {}
  for _, o in ipairs(M.options) do all[#all + 1] = o end
  if with and with.workspace then
    for _, o in ipairs(M.workspace_options) do all[#all + 1] = o end
  end
  for _, o in ipairs(M.mesh_options) do all[#all + 1] = o end
  for _, o in ipairs(own) do all[#all + 1] = o end
  return all
end

-- "A,B" as two numbers (positive when `positive`), or fails naming `command` and `flag`.
function M.pair(text, flag, command, positive)
  local num = "%s*([-+]?[%d.]+[eE]?[-+]?%d*)%s*"
  local a, b = tostring(text):match("^" .. num .. "," .. num .. "$")
  a, b = tonumber(a), tonumber(b)
  if not a or not b or (positive and (a <= 0 or b <= 0)) then
    cli.fail(command, ("%s must be two %snumbers A,B in mm, got '%s'"):format(flag,
      positive and "positive " or "", tostring(text)))
  end
  return a, b
end

-- The --view arguments as {{rgb =, depth =, camera =}, ...} (rgb may be nil), or fails naming
-- `command`. Each is "key=FILE" pairs separated by commas (keys rgb, depth, camera).
function M.views(opt, command)
  local views = {}
  for k, text in ipairs(opt.view or {}) do
    local v = {}
    for part in (tostring(text) .. ","):gmatch("([^,]*),") do
      local key, file = part:match("^%s*(%w+)%s*=%s*(.-)%s*$")
      if not key or (key ~= "rgb" and key ~= "depth" and key ~= "camera") or file == "" then
        cli.fail(command, ("--view %d: '%s' is not rgb=FILE, depth=FILE or camera=FILE (in '%s')"):format(k, part, text))
      end
      if v[key] then cli.fail(command, ("--view %d names %s twice: '%s'"):format(k, key, text)) end
      v[key] = file
    end
    if not v.depth or not v.camera then
      cli.fail(command, ("--view %d needs depth=FILE and camera=FILE (rgb=FILE is optional), got '%s'"):format(k, text))
    end
    views[#views + 1] = v
  end
  return views
end

-- The workspace fields of opt (--workspace, --workspace-mm, --centre-mm) added to the scene
-- options `v`; fails naming `command` for a bad or contradictory value.
function M.workspace_fields(opt, command, v)
  if opt.workspace and opt.workspace_mm then
    cli.fail(command, ("give --workspace %s or --workspace-mm W,H, not both"):format(opt.workspace))
  end
  if opt.workspace == "auto" and opt.centre_mm then
    cli.fail(command, "--workspace auto centres the scene on the support region: leave out --centre-mm")
  end
  if opt.workspace == "auto" then v.workspace = "auto" end
  if opt.workspace_mm then v.workspace_mm = { M.pair(opt.workspace_mm, "--workspace-mm", command, true) } end
  if opt.centre_mm then v.centre_mm = { M.pair(opt.centre_mm, "--centre-mm", command, false) } end
  return v
end

-- Camera input without --workspace, --workspace-mm or --centre-mm gets `mode` ("auto" or
-- "square"); opt.workspace_default then says it was not asked for, so that a frame whose support
-- region cannot be fitted falls back to the square with a warning instead of an error.
function M.default_workspace(opt, mode)
  if opt.workspace or opt.workspace_mm or opt.centre_mm then return end
  opt.workspace, opt.workspace_default = mode, true
end

-- Whether an error message is the auto workspace failing to fit the support (no support region,
-- or a fit outside the size limits): what the default workspace falls back to the square on.
function M.workspace_fit_failed(message)
  return tostring(message):find("workspace auto", 1, true) ~= nil
end

-- fn(v) for a scene; when the workspace is auto by default and cannot be fitted, the square
-- instead, with a warning naming `file`.
local function with_workspace_fallback(opt, command, file, fn, v, ...)
  if not (opt.workspace_default and v.workspace == "auto") then return M.naming(file, fn, v, ...) end
  local r = table.pack(pcall(fn, v, ...))
  if r[1] then return table.unpack(r, 2, r.n) end
  local message = tostring(r[2])
  if not M.workspace_fit_failed(message) then return M.naming(file, fn, v, ...) end
  io.stderr:write(("xgrasp %s: warning: %s: the workspace could not be fitted to the support (%s): " ..
    "the %d px square instead (--workspace square says so; --workspace-mm W,H sets a size)\n"):format(
    command, file ~= "" and file or "the views", message:gsub("^.-workspace auto: ", ""), v.size_px or 224))
  v.workspace = nil
  return M.naming(file, fn, v, ...)
end

-- The canonical scene from whichever input `opt` names (exactly one), reprojected at `view`
-- ({size_px, res_mm}) for camera inputs. Fails with a usage error naming `command`.
function M.scene(opt, command, view)
  local camera_file = opt.intrinsics or opt.camera
  local views = M.views(opt, command)
  local sources = (opt.scene and 1 or 0) + (opt.depth and 1 or 0) + (opt.cloud and 1 or 0) + (opt.mesh and 1 or 0) +
    (opt.synthetic and 1 or 0) + (#views > 0 and 1 or 0)
  if sources ~= 1 then
    cli.fail(command, "give exactly one input: --scene, --depth (with --intrinsics), --view (repeatable), --cloud, --mesh or --synthetic")
  end
  local workspace = (opt.workspace and not opt.workspace_default) or opt.workspace_mm or opt.centre_mm
  if workspace and not (opt.depth or opt.cloud or #views > 0) then
    cli.fail(command, "--workspace, --workspace-mm and --centre-mm apply to camera inputs (--depth, --view, --cloud)")
  end
  if #views > 0 then
    if opt.rgb or camera_file then cli.fail(command, "--rgb and --intrinsics go with --depth; a --view names its own files") end
    local v = M.workspace_fields(opt, command, { size_px = view.size_px, res_mm = view.res_mm })
    for k, f in ipairs(views) do v[k] = f end
    return with_workspace_fallback(opt, command, "", xg.scene.from_views, v)  -- its errors name the view and file
  end
  if opt.mesh then return M.mesh_scene(opt, command, view) end
  if opt.synthetic then
    return xg.scene.synthetic({ seed = opt.synthetic_seed, split = "test", size_px = view.size_px, res_mm = view.res_mm })
  end
  if (opt.depth and not camera_file) or (camera_file and not opt.depth) then
    cli.fail(command, "--depth and --intrinsics go together")
  end
  if opt.scene then return xg.scene.load(opt.scene) end
  local v = M.workspace_fields(opt, command, { size_px = view.size_px, res_mm = view.res_mm })
  if opt.depth then
    v.rgb, v.depth, v.camera = opt.rgb, opt.depth, camera_file
    return with_workspace_fallback(opt, command, opt.depth, xg.scene.from_rgbd, v)
  end
  local cloud = xg.cloud.load(opt.cloud)
  return with_workspace_fallback(opt, command, opt.cloud, function(o) return cloud:to_scene(o) end, v)
end

-- fn(...); on an error, its message (prefixed by `file` when it does not name it: the plane fit
-- and the reprojection do not know which file their points came from) and exit 1.
function M.naming(file, fn, ...)
  local r = table.pack(pcall(fn, ...))
  if r[1] then return table.unpack(r, 2, r.n) end
  local message = tostring(r[2])
  if not message:find(file, 1, true) then message = ("'%s': %s"):format(file, message) end
  io.stderr:write(message .. "\n")
  xg.exit(1)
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
