-- predict_frames: `xgrasp predict --frames DIR|-`, many frames in one process (the model, the
-- atlas and the plugins load once). Frame folders are camera frames (depth.png or depth.tiff,
-- camera.json, optional rgb.png: scripts/lib/real_frames.lua) or scene folders (scene.json);
-- DIR's sub-folders, or one path per line of standard input with "-". Each frame's grasp.json
-- and overlay.png go to OUT/NAME/ as soon as it is done, the run's OUT/summary.json at the end.
-- A frame that cannot be read is reported by name and skipped; the others go on.
--
--   require("predict_frames").run({ opt = opt, res_mm = res_mm, refusal = fn(scene) -> message?,
--     predict_scene = fn(scene, out, save_scene, warm) -> status, grasp, load_gripper = fn() })
local cli = require("cli")
local inputs = require("inputs")
local real = require("real_frames")

local M = {}

-- The frame folders under `root` (sorted; `root` itself when it is a frame): every sub-folder
-- whose name does not start with a dot. Fails naming `root` when there is none.
function M.dirs(root)
  if not xg.fs.exists(root) then cli.fail("predict", ("--frames: '%s' does not exist"):format(root)) end
  if xg.fs.exists(root .. "/camera.json") or xg.fs.exists(root .. "/scene.json") then return { root } end
  local ok, names = pcall(xg.fs.list, root)
  if not ok then cli.fail("predict", ("--frames: '%s' is not a folder"):format(root)) end
  local dirs = {}
  for _, name in ipairs(names) do
    local path = root .. "/" .. name
    if name:sub(1, 1) ~= "." and pcall(xg.fs.list, path) then dirs[#dirs + 1] = path end
  end
  if #dirs == 0 then
    cli.fail("predict", ("--frames: '%s' holds no frame folder (a camera frame: depth.png, camera.json; or a scene folder: scene.json)"):format(root))
  end
  return dirs
end

-- The scene of one frame folder at the predictor's resolution; raises a message naming the
-- frame and the file that is missing or bad.
function M.scene(dir, name, view)
  if xg.fs.exists(dir .. "/scene.json") then return xg.scene.load(dir) end
  if not pcall(xg.fs.list, dir) then
    error(("frame '%s': '%s' is not a folder"):format(name, dir), 0)
  end
  if not xg.fs.exists(dir .. "/camera.json") then
    error(("frame '%s': '%s' holds neither scene.json (a scene folder) nor camera.json (a camera frame)"):format(
      name, dir), 0)
  end
  local f, message = real.camera_files(dir)
  if not f then error(message, 0) end
  local v = {}
  for k, x in pairs(view) do v[k] = x end
  v.rgb, v.depth, v.camera, v.name = f.rgb, f.depth, f.camera, name
  local fallback = v.fallback_square
  v.fallback_square = nil
  local ok, scene = pcall(xg.scene.from_rgbd, v)
  if ok then return scene end
  -- The workspace auto by default, and this frame's support region cannot be fitted: the square.
  if not (fallback and inputs.workspace_fit_failed(scene)) then error(scene, 0) end
  io.stderr:write(("xgrasp predict: warning: frame '%s': the workspace could not be fitted to the support: " ..
    "the %d px square instead\n"):format(name, v.size_px or 224))
  v.workspace = nil
  return xg.scene.from_rgbd(v)
end

-- "message" without a leading "frame 'NAME': " (added back once).
local function naming(name, message)
  message = tostring(message)
  local prefix = ("frame '%s': "):format(name)
  if message:sub(1, #prefix) == prefix then return message end
  return prefix .. message
end

-- The frames of `source` ("-": standard input, else a folder) one at a time: a function that
-- returns the next path or nil, and the number of frames (nil for standard input).
local function frames_of(source)
  if source == "-" then
    local lines = io.stdin:lines()
    return function()
      while true do
        local line = lines()
        if line == nil then return nil end
        line = line:match("^%s*(.-)%s*$")
        if line ~= "" and line:sub(1, 1) ~= "#" then return (line:gsub("/+$", "")) end
      end
    end, nil
  end
  local dirs = M.dirs(source)
  local k = 0
  return function()
    k = k + 1
    return dirs[k]
  end, #dirs
end

local function percentile(list, q)
  if #list == 0 then return 0 / 0 end
  local s = {}
  for k, v in ipairs(list) do s[k] = v end
  table.sort(s)
  return s[math.max(1, math.ceil(q * #s))]
end

function M.run(ctx)
  local opt, t_start = ctx.opt, ctx.t_start or xg.time.now()
  local view = inputs.workspace_fields(opt, "predict", { size_px = 224, res_mm = ctx.res_mm })
  view.fallback_square = opt.workspace_default and view.workspace == "auto" or nil
  local gripper = ctx.load_gripper()
  local next_frame, total = frames_of(opt.frames)
  xg.fs.mkdir(opt.out)
  -- Each file is renamed into place whole as before, and the disk flushed once a second (and at
  -- the end) instead of after every file: a few milliseconds a file.
  xg.fs.defer_sync(true)
  local last_sync = xg.time.now()
  local stream = total == nil
  local bar = (not stream) and require("progress").new(total, "predict", "frames") or nil
  local used, rows = {}, {}
  local counts = { grasp = 0, none = 0, error = 0 }
  local grasp_ms, load_ms, write_ms = {}, {}, {}
  local warm = true
  local t_first = xg.time.now()
  -- A frame's line: problems (errors, warnings, no grasp) on standard error; with standard input
  -- every frame's line on standard output too, as it is done (for a program reading it).
  local function report(line, problem)
    if problem then io.stderr:write((bar and bar.tty and "\r\27[K" or "") .. line .. "\n") end
    if stream then
      print(line)
      io.stdout:flush()
    end
  end
  while true do
    local dir = next_frame()
    if dir == nil then break end
    -- The output folder: the frame folder's name, made unique (name-2, name-3, ...).
    local base = xg.fs.safe_name(dir:match("([^/]+)$") or dir)
    local name, n = base, 1
    while used[name] do
      n = n + 1
      name = ("%s-%d"):format(base, n)
    end
    used[name] = true
    local row = { frame = dir, name = name, out = name }
    local t0 = xg.time.now()
    local ok, scene = pcall(M.scene, dir, name, view)
    local t1 = xg.time.now()
    local refused = ok and ctx.refusal(scene)
    if not ok or refused then
      row.status, row.message = "error", naming(name, ok and refused or scene)
      row.out = nil
      counts.error = counts.error + 1
      report("error     " .. row.message, true)
    else
      local out = opt.out .. "/" .. name
      local pok, status, grasp = pcall(ctx.predict_scene, scene, out, opt.save_scenes, warm)
      warm = false
      local t2 = xg.time.now()
      if not pok then
        row.status, row.message = "error", naming(name, status)
        row.out = nil
        counts.error = counts.error + 1
        report("error     " .. row.message, true)
      else
        load_ms[#load_ms + 1] = 1000 * (t1 - t0)
        if grasp.timing_ms then
          grasp_ms[#grasp_ms + 1] = grasp.timing_ms.total
          write_ms[#write_ms + 1] = math.max(0, 1000 * (t2 - t1) - grasp.timing_ms.total)
        end
        row.timing_ms = grasp.timing_ms
        if grasp.warning then report(("warning   frame '%s': %s"):format(name, grasp.warning), true) end
        if status == 0 then
          row.status = "grasp"
          row.point_px, row.angle_deg, row.width_mm, row.score = grasp.point_px, grasp.angle_deg, grasp.width_mm, grasp.score
          row.confidence, row.lift_confidence = grasp.confidence, grasp.lift_confidence
          counts.grasp = counts.grasp + 1
          report(("grasp     %s: point (%d, %d) px, angle %.0f deg, width %.1f mm, score %.3f, %.1f ms"):format(name,
            grasp.point_px[1], grasp.point_px[2], grasp.angle_deg, grasp.width_mm, grasp.score, grasp.timing_ms.total))
        else
          row.status, row.message = "none", grasp.message
          counts.none = counts.none + 1
          report(("none      %s: %s"):format(name, grasp.message), true)
        end
      end
    end
    row.wall_ms = 1000 * (xg.time.now() - t0)
    rows[#rows + 1] = row
    if xg.time.now() - last_sync > 1 then
      xg.fs.sync()
      last_sync = xg.time.now()
    end
    if bar then bar:step() end
  end
  if bar then bar:finish() end
  local t_end = xg.time.now()
  local summary = {
    gripper = gripper:name(), method = opt.method, source = opt.frames, frames = rows,
    counts = { frames = #rows, grasp = counts.grasp, none = counts.none, error = counts.error },
    timing = {
      wall_s = t_end - t_start, frames_s = t_end - t_first, setup_s = t_first - t_start,
      grasp_ms_median = cli.median(grasp_ms), grasp_ms_p90 = percentile(grasp_ms, 0.9),
      grasp_ms_sum = (function() local s = 0 for _, v in ipairs(grasp_ms) do s = s + v end return s end)(),
      load_ms_median = cli.median(load_ms), write_ms_median = cli.median(write_ms),
    },
  }
  xg.json.write(opt.out .. "/summary.json", summary)
  xg.fs.sync()
  xg.fs.defer_sync(false)
  local t = summary.timing
  local errors = {}
  for _, r in ipairs(rows) do
    if r.status == "error" then errors[#errors + 1] = "'" .. r.name .. "'" end
  end
  print(("summary   %d frames: %d with a grasp, %d without a feasible grasp, %d unreadable%s"):format(#rows,
    counts.grasp, counts.none, counts.error, #errors > 0 and (" (" .. table.concat(errors, ", ") .. ")") or ""))
  if #grasp_ms > 0 then
    print(("timing    grasp %.1f ms median (p90 %.1f), reading %.1f ms, writing %.1f ms a frame; %.2f s for the frames, %.2f s before the first (the model, the gripper, its atlas)"):format(
      t.grasp_ms_median, t.grasp_ms_p90, t.load_ms_median, t.write_ms_median, t.frames_s, t.setup_s))
  end
  print("wrote     " .. opt.out .. "/summary.json and a folder per frame")
  if #rows == 0 then cli.fail("predict", "--frames -: standard input named no frame folder") end
  xg.exit(counts.error > 0 and 2 or (counts.none > 0 and 3 or 0))
end

return M
