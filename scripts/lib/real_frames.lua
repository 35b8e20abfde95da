-- real_frames: real RGB-D frame folders (docs/design.md "Real cameras"), as `eval --real` reads
-- them and any command that runs on real frames can: the folders under a root, each frame's files,
-- its ground truth carried into the canonical scene, and where a grasp centre lies in that scene.
--
--   local real = require("real_frames")
--   for _, dir in ipairs(real.dirs(root, "eval --real")) do
--     local scene, info = real.load(real.files(dir, "eval --real"), "eval --real",
--       { size_px = 224, res_mm = 1.5, depth_only = false })
--     local at = real.where(real.facts(scene), u, v)   -- {on_object, unseen, near_edge}
--   end
--
-- A bad folder is a usage error (cli.fail, exit 2) naming the file that is missing or bad.
local cli = require("cli")

local M = {}

-- A grasp whose centre lies this close to the canvas edge, with unmeasured pixels this close to
-- it, is in unseen space: its fingers land on what the camera never saw.
M.EDGE_MM = 18
local EDGE_MM = M.EDGE_MM

-- The camera files of one frame folder, without its ground truth: {dir, name, camera, depth, rgb?}
-- (depth.png, .tiff or .tif; rgb.png or .jpg), or nil and a message naming the missing file.
function M.camera_files(dir)
  local f = { dir = dir, name = dir:match("([^/]+)/*$") or dir }
  local function at(name) return dir .. "/" .. name end
  if not xg.fs.exists(at("camera.json")) then
    return nil, ("frame '%s': '%s' is missing (the camera's intrinsics)"):format(f.name, at("camera.json"))
  end
  f.camera = at("camera.json")
  for _, name in ipairs({ "depth.png", "depth.tiff", "depth.tif" }) do
    if not f.depth and xg.fs.exists(at(name)) then f.depth = at(name) end
  end
  if not f.depth then
    return nil, ("frame '%s': '%s' (or depth.tiff) is missing"):format(f.name, at("depth.png"))
  end
  for _, name in ipairs({ "rgb.png", "rgb.jpg" }) do
    if not f.rgb and xg.fs.exists(at(name)) then f.rgb = at(name) end
  end
  return f
end

-- The files of one frame folder; a missing depth, camera or ground truth is an error naming the
-- file that should be there.
function M.files(dir, command)
  local f, message = M.camera_files(dir)
  if not f then cli.fail(command, message) end
  local function at(name) return dir .. "/" .. name end
  if xg.fs.exists(at("mask.png")) then
    f.mask = at("mask.png")
  elseif xg.fs.exists(at("background.depth.png")) or xg.fs.exists(at("background.depth.tiff")) then
    f.background_depth = xg.fs.exists(at("background.depth.png")) and at("background.depth.png") or at("background.depth.tiff")
    if xg.fs.exists(at("background.color.png")) then f.background_rgb = at("background.color.png") end
  else
    cli.fail(command, ("frame '%s': no ground truth: '%s' or '%s' is needed"):format(f.name, at("mask.png"),
      at("background.depth.png")))
  end
  -- Colour is optional: a colour image of another size than its depth image is not registered to
  -- it, so the frame is used without that colour (a warning names both files) rather than not at
  -- all. An unreadable image is left to the loaders, whose errors name it.
  local function size_of(path)
    local ok, img = pcall(xg.image.load, path)
    if ok then return img:width(), img:height() end
  end
  local function check_colour(colour_key, depth_path, what)
    local colour = f[colour_key]
    if not colour then return end
    local cw, ch = size_of(colour)
    local dw, dh = size_of(depth_path)
    if cw and dw and (cw ~= dw or ch ~= dh) then
      io.stderr:write(("xgrasp %s: frame '%s': '%s' is %d x %d but '%s' is %d x %d: %s is not used\n"):format(
        command, f.name, colour, cw, ch, depth_path, dw, dh, what))
      f[colour_key] = nil
    end
  end
  check_colour("rgb", f.depth, "its colour")
  if f.background_depth then check_colour("background_rgb", f.background_depth, "the background's colour") end
  return f
end

-- The frame folders under `root` (sorted; `root` itself when it is one frame): sub-folders with a
-- camera.json or a depth image. Other files (a README) are skipped; a sub-folder with neither is
-- an error naming it, so a typo does not silently drop a frame.
function M.dirs(root, command)
  if not xg.fs.exists(root) then cli.fail(command, ("--real: '%s' does not exist"):format(root)) end
  if xg.fs.exists(root .. "/camera.json") then return { root } end
  local ok, names = pcall(xg.fs.list, root)
  if not ok then cli.fail(command, ("--real: '%s' is not a folder"):format(root)) end
  local dirs = {}
  for _, name in ipairs(names) do
    local path = root .. "/" .. name
    if name:sub(1, 1) ~= "." and pcall(xg.fs.list, path) then dirs[#dirs + 1] = path end
  end
  if #dirs == 0 then cli.fail(command, ("--real: '%s' holds no frame folder (rgb.png, depth.png, camera.json, mask.png or background.depth.png)"):format(root)) end
  return dirs
end

-- The scenes of every frame folder under `root` (M.dirs, M.files, M.load), for commands that time
-- or soak the predictor on real frames; `view` as M.load takes it.
function M.scenes(root, command, view)
  local scenes = {}
  for _, dir in ipairs(M.dirs(root, command)) do
    scenes[#scenes + 1] = M.load(M.files(dir, command), command, view)
  end
  return scenes
end

-- A frame's ground-truth labels (depth pixels) and its scene with those labels as the objects.
function M.load(f, command, view)
  local function fail(err)
    local message = tostring(err)
    cli.fail(command, ("frame '%s': %s"):format(f.name, message))
  end
  local ok, labels, info = pcall(xg.cloud.frame_labels, { depth = f.depth, camera = f.camera, rgb = f.rgb,
    mask = f.mask, background_depth = f.background_depth, background_rgb = f.background_rgb })
  if not ok then fail(labels) end
  -- view.depth_only: the methods see no colour (as `predict` without --rgb); the ground truth
  -- still uses it (a background capture's colour difference).
  local ok2, scene = pcall(xg.scene.from_rgbd, { rgb = (not view.depth_only) and f.rgb or nil, depth = f.depth,
    camera = f.camera, size_px = view.size_px, res_mm = view.res_mm, labels = labels, name = f.name })
  if not ok2 then fail(scene) end
  local pose = xg.json.read(f.camera).world_from_camera ~= nil
  info.pose = pose
  info.objects_image = info.objects
  info.objects = nil
  info.objects_scene = #scene:objects()
  return scene, info
end

-- Per-pixel facts of a scene the judging reads often: measured (valid) and ground truth.
function M.facts(scene)
  local w, h = scene:width(), scene:height()
  local valid, object = {}, {}
  local mask = scene:mask()
  local n_valid = 0
  for v = 0, h - 1 do
    for u = 0, w - 1 do
      local k = v * w + u
      valid[k] = scene:height_mm(u, v) ~= nil
      object[k] = mask:get(u, v) ~= 0
      if valid[k] then n_valid = n_valid + 1 end
    end
  end
  return { w = w, h = h, valid = valid, object = object, valid_fraction = n_valid / (w * h),
    edge_px = EDGE_MM / scene:mm_per_px() }
end

-- Where a grasp centre lies: on an object (ground truth); in unseen space: on an unmeasured
-- pixel, off the canvas, or within EDGE_MM of a canvas edge whose nearest stretch (the edge
-- pixels within EDGE_MM of the centre's foot on that edge) the camera did not see, so the fingers
-- reach out into what was never measured (the corners outside the view after levelling); near
-- the edge at all.
function M.where(facts, u, v)
  local w, h, r = facts.w, facts.h, facts.edge_px
  if u < 0 or v < 0 or u >= w or v >= h then return { on_object = false, unseen = true, near_edge = true } end
  local unseen = not facts.valid[v * w + u]
  local near = false
  -- Each edge within r: its pixels within r of (u, v), walked along the edge.
  local edges = {
    { d = u, along = v, n = h, at = function(t) return 0, t end },
    { d = w - 1 - u, along = v, n = h, at = function(t) return w - 1, t end },
    { d = v, along = u, n = w, at = function(t) return t, 0 end },
    { d = h - 1 - v, along = u, n = w, at = function(t) return t, h - 1 end },
  }
  for _, e in ipairs(edges) do
    if e.d < r then
      near = true
      local reach = math.floor(math.sqrt(r * r - e.d * e.d))
      local invalid, count = 0, 0
      for t = math.max(0, e.along - reach), math.min(e.n - 1, e.along + reach) do
        local eu, ev = e.at(t)
        count = count + 1
        if not facts.valid[ev * w + eu] then invalid = invalid + 1 end
      end
      -- Most of that stretch unmeasured: the camera never saw beyond this grasp.
      if count > 0 and invalid * 2 >= count then unseen = true end
    end
  end
  return { on_object = facts.object[v * w + u], unseen = unseen, near_edge = near }
end

return M
