-- xgrasp eval --real DIR: every method on real RGB-D frames, judged by the decision rule against
-- each frame's own ground truth (a mask, or the objects that differ from an empty background
-- capture), carried into the scene through the same levelling and reprojection as the depth.
local cli = require("cli")
local progress = require("progress")
local methods = require("methods")
local cal = require("calibration")

local NOVEL = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3"
local DEFAULT_METHODS = "search,awp,analytic_pcl,truth"

local real = require("real_frames")
local EDGE_MM = real.EDGE_MM

-- The methods of --methods (methods.parse: a renamed one with a warning), as {m =, name =}.
local function parse_methods(list, command)
  local out = {}
  for _, m in ipairs(methods.parse(list, command)) do out[#out + 1] = { m = m, name = m.name } end
  return out
end

-- "search=0.5,truth=0.8" -> {search = 0.5, truth = 0.8}
local function parse_floors(text, command, known)
  local floors = {}
  if not text then return floors end
  for _, item in ipairs(cli.list(text)) do
    local name, value = item:match("^([%w_]+)=([%d%.]+)$")
    local f = tonumber(value)
    if not name or not f or f < 0 or f > 1 then
      cli.fail(command, ("--min-passes: '%s' is not METHOD=FRACTION (a fraction in [0, 1])"):format(item))
    end
    name = methods.current(name, command)
    if not known[name] then cli.fail(command, ("--min-passes: method '%s' is not among --methods"):format(name)) end
    floors[name] = f
  end
  return floors
end

-- nil for no values (absent from the JSON, "-" in the tables).
local function median(xs) return #xs > 0 and cli.median(xs) or nil end
local function ms_text(x) return x and ("%.1f"):format(x) or "-" end

-- The confidence of each trial: the method's calibrated score where it has a calibration, else
-- its score when that is a probability, else its rank share (a "none" answer: 0, it fails).
local function confidences(trials, fit)
  local unit = true
  for _, t in ipairs(trials) do
    if t.score and (t.score < 0 or t.score > 1) then unit = false end
  end
  local out, kind = {}, fit and "calibrated" or (unit and "score" or "rank")
  if kind == "rank" then
    local list = {}
    for k, t in ipairs(trials) do list[k] = { score = t.feasible and t.score or -math.huge, success = t.passes } end
    for k, p in ipairs(cal.normalise(list)) do out[k] = trials[k].feasible and p.score or 0 end
  else
    for k, t in ipairs(trials) do
      if not t.feasible or not t.score then out[k] = 0
      elseif fit and t.geometry_fallback ~= nil then
        out[k] = cal.search_confidence(fit, t)  -- the search's, as predict reads it
      elseif fit then out[k] = cal.apply(fit, t.score)
      else out[k] = t.score end
    end
  end
  return out, kind
end

-- The figures of a set of trials: passes, on object, feasible, median ms, unseen, near edge, ECE.
local function summarise(trials, fit)
  local s = { n = #trials, passes = 0, on_object = 0, feasible = 0, unseen = 0, near_edge = 0, errors = 0,
    fails_r1 = 0, fails_r2 = 0, fails_r3 = 0 }
  local ms, all_ms = {}, {}
  for _, t in ipairs(trials) do
    if t.error then s.errors = s.errors + 1 end
    if t.passes then s.passes = s.passes + 1 end
    if t.on_object then s.on_object = s.on_object + 1 end
    if t.feasible and not t.passes then
      if t.r1 == false then s.fails_r1 = s.fails_r1 + 1 end
      if t.r2 == false then s.fails_r2 = s.fails_r2 + 1 end
      if t.r3 == false then s.fails_r3 = s.fails_r3 + 1 end
    end
    if t.feasible then
      s.feasible = s.feasible + 1
      if t.unseen then s.unseen = s.unseen + 1 end
      if t.near_edge then s.near_edge = s.near_edge + 1 end
    end
    if t.ms then
      all_ms[#all_ms + 1] = t.ms
      if t.feasible then ms[#ms + 1] = t.ms end
    end
  end
  local n = math.max(1, s.n)
  s.pass_rate, s.on_object_rate, s.feasible_rate = s.passes / n, s.on_object / n, s.feasible / n
  -- The time of an answer (as predict reports it); "no feasible grasp" takes longer (every
  -- candidate fails), so the median over all trials is kept too.
  s.ms_median, s.ms_median_all = median(ms), median(all_ms)
  local conf, kind = confidences(trials, fit)
  local pairs_ = {}
  for k, t in ipairs(trials) do pairs_[k] = { score = conf[k], success = t.passes } end
  local r = cal.reliability(pairs_, 10)
  s.ece, s.confidence = r.ece, kind
  local mean = 0
  for _, c in ipairs(conf) do mean = mean + c end
  s.mean_confidence = #conf > 0 and mean / #conf or 0 / 0
  return s
end

local function pct(x) return x == x and ("%.1f"):format(100 * x) or "-" end

return function(argv)
  local command = "eval --real"
  local spec = {
    command = command,
    usage = "DIR [--out DIR] [--methods " .. DEFAULT_METHODS .. "] [--grippers LIST] [--frames LIST]\n" ..
      "        [--search-model DIR] [--awp-model DIR] [--size-px 224] [--no-overlays] [--min-passes METHOD=F,...]",
    summary = "Judges the grasp methods on real RGB-D frames. DIR holds one folder per frame: rgb.png\n" ..
      "(optional), depth.png (16-bit x the camera's depth_scale) or depth.tiff (float metres), camera.json\n" ..
      "(intrinsics, depth_scale, world_from_camera when known) and the ground truth, either mask.png\n" ..
      "(object pixels, instances as connected components, or a label image: 16-bit, or 8-bit grey\n" ..
      "or colour with one value or colour per object) or\n" ..
      "background.depth.png (+ background.color.png): the empty view, the objects being what is more\n" ..
      "than 2 cm nearer, or differs by more than 0.3 in a colour channel (xg.cloud.frame_labels).\n" ..
      "Each frame is levelled and reprojected into the canonical scene, its ground truth with it\n" ..
      "(the labels travel with the depth pixels). Every method predicts one grasp per frame and\n" ..
      "gripper from what a robot has (never the masks, except truth, the decision rule on the\n" ..
      "frame's own masks: the reference); the decision rule R1-R3 against the masks decides\n" ..
      "whether it passes. Methods: search (the default predictor), awp (the paper's GPP + AWP),\n" ..
      "analytic_pcl (the exact rule on PCL segments of the height map), truth; any other of\n" ..
      table.concat(methods.names, ", ") .. " too.\n" ..
      "Prints and writes per method and gripper: passes (the rule passes against the masks), on\n" ..
      "object (the grasp centre is on a ground-truth object), feasible (the method gave an answer),\n" ..
      "median ms, ECE (expected calibration error of the confidence, 10 bins: the calibrated score\n" ..
      "where the method has a calibration), unseen (answers whose centre is on an unmeasured pixel,\n" ..
      "or within " .. EDGE_MM .. " mm of a canvas edge that is mostly unmeasured there).\n" ..
      "Writes OUT/report.json (settings, frames, results, every trial), OUT/table.md and\n" ..
      "OUT/overlays/FRAME-GRIPPER.png (each method's grasp on the scene, then the height and the\n" ..
      "ground-truth mask).",
    options = {
      { "real", arg = "DIR", help = "folder of frame folders (or one frame folder)", required = true },
      { "out", arg = "DIR", help = "output folder", default = "eval-real" },
      { "methods", arg = "LIST", help = "methods to judge (comma-separated)", default = DEFAULT_METHODS },
      { "grippers", arg = "LIST", help = "comma-separated gripper names or paths", default = NOVEL },
      { "frames", arg = "LIST", help = "only these frame folders (by name)" },
      { "search-model", arg = "DIR", help = "the search predictor's model (default: " .. require("predictors").default_model.search .. ")" },
      { "awp-model", arg = "DIR", help = "the GPP + AWP model (default: " .. require("models").default .. ")" },
      { "size-px", arg = "PX", help = "scene size (the canvas is size x the model's resolution)", default = 224, type = "integer", min = 32, max = 2048 },
      { "threads", arg = "N", help = "decision-rule threads of the analytic search (0 = all cores)", default = 0, type = "integer", min = 0, max = 1024 },
      { "depth-only", help = "the methods see no colour (rgb.png unread for them, as `predict` without --rgb); the ground truth is the same", flag = true },
      { "no-overlays", help = "skip the overlay sheets", flag = true },
      { "overlay-scale", arg = "N", help = "overlay sheets: output pixels per scene pixel", default = 2, type = "integer", min = 1, max = 4 },
      { "min-passes", arg = "LIST", help = "METHOD=F,...: exit with status 1 when a method's pass rate over all frames and grippers is below F" },
    },
    epilog = "Exit status: 0 done, 1 a --min-passes floor missed, 2 a usage error or a bad frame folder\n" ..
      "(the message names the file).",
  }
  -- --help anywhere (even right after --real, which would take it as its folder).
  for _, a in ipairs(argv) do
    if a == "--help" or a == "-h" then cli.parse(spec, { "--help" }) end
  end
  local opt = cli.parse(spec, argv)
  local t_start = xg.time.now()
  local list = parse_methods(opt.methods, command)
  local known = {}
  for _, e in ipairs(list) do known[e.name] = true end
  local floors = parse_floors(opt.min_passes, command, known)

  -- Frames: every folder is checked for its files before any work, so a missing one fails at once.
  local dirs = real.dirs(opt.real, command)
  if opt.frames then
    local want, found = {}, {}
    for _, n in ipairs(cli.list(opt.frames)) do want[n] = true end
    local kept = {}
    for _, d in ipairs(dirs) do
      local n = d:match("([^/]+)/*$")
      if want[n] then kept[#kept + 1], found[n] = d, true end
    end
    for n in pairs(want) do
      if not found[n] then cli.fail(command, ("--frames: no frame '%s' in '%s'"):format(n, opt.real)) end
    end
    dirs = kept
  end
  local files = {}
  for k, d in ipairs(dirs) do files[k] = real.files(d, command) end

  local registry_list = {}
  for _, e in ipairs(list) do registry_list[#registry_list + 1] = e.m end
  local ok_ctx, ctx = pcall(methods.context, { methods = registry_list, model = opt.awp_model,
    search = opt.search_model, threads = opt.threads })
  if not ok_ctx then cli.fail(command, tostring(ctx)) end
  local res_mm = ctx.mm_per_px
  local view = { size_px = opt.size_px, res_mm = res_mm, depth_only = opt.depth_only or false }

  local grippers = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local ok, g = pcall(xg.gripper.load, name)
    if not ok then cli.fail(command, "--grippers: " .. tostring(g)) end
    local atlas = g:atlas({ res_mm = res_mm })
    grippers[#grippers + 1] = { name = g:name(), fingers = g:fingers(), atlas = atlas, rule = xg.label.rule(atlas) }
  end
  if #grippers == 0 then cli.fail(command, "--grippers: no gripper given") end

  -- Frames are loaded one at a time, judged by every method and gripper, and dropped.
  local trials, frames = {}, {}
  local out = opt.out
  xg.fs.mkdir(out)
  if not opt.no_overlays then xg.fs.mkdir(out .. "/overlays") end
  local bar = progress.new(#files * #grippers * #list, "eval real", "grasps")
  local warmed = false
  for _, f in ipairs(files) do
    local scene, info = real.load(f, command, view)
    local facts = real.facts(scene)
    info.name = f.name
    info.ground_truth = f.mask and "mask" or "background"
    info.valid_fraction = facts.valid_fraction
    frames[#frames + 1] = info
    if info.objects_scene == 0 then
      io.stderr:write(("xgrasp eval --real: frame '%s': no ground-truth object inside the %d px canvas\n"):format(
        f.name, opt.size_px))
    end
    -- Warm-up (LibTorch's first calls allocate and pick kernels): one untimed grasp per method.
    if not warmed then
      for _, e in ipairs(list) do pcall(e.m.predict, ctx, scene, grippers[1]) end
      warmed = true
    end
    for _, g in ipairs(grippers) do
      local panels = {}
      for _, e in ipairs(list) do
        local rec = { frame = f.name, gripper = g.name, method = e.name }
        local ok, grasp = pcall(e.m.predict, ctx, scene, g)
        if ok then
          local u, v = grasp.point_px[1], grasp.point_px[2]
          rec.feasible = not grasp.none
          rec.ms = grasp.ms
          if rec.feasible then
            rec.point_px, rec.angle_index, rec.width_index = { u, v }, grasp.angle_index, grasp.width_index
            rec.score, rec.agreement, rec.geometry_fallback = grasp.score, grasp.agreement, grasp.geometry_fallback
            local inside = u >= 0 and v >= 0 and u < facts.w and v < facts.h
            if inside then
              local c = g.rule:check(scene, u, v, grasp.angle_index, grasp.width_index)
              rec.passes, rec.r1, rec.r2, rec.r3 = c.passes, c.r1, c.r2, c.r3
              rec.centre_offset_mm = c.centre_offset_mm
            else
              rec.passes = false
            end
            local at = real.where(facts, u, v)
            rec.on_object, rec.unseen, rec.near_edge = at.on_object, at.unseen, at.near_edge
          else
            rec.passes, rec.on_object = false, false
          end
        else
          rec.error, rec.passes, rec.feasible, rec.on_object = tostring(grasp), false, false, false
        end
        trials[#trials + 1] = rec
        if not opt.no_overlays then
          -- The gripper is in the file name; the caption says what the method did.
          local caption
          if rec.error then caption = e.name .. ": error"
          elseif not rec.feasible then caption = e.name .. ": no feasible grasp"
          else
            -- A failure names the parts of the rule it breaks against the frame's masks.
            local broke = {}
            if not rec.passes then
              if rec.r1 == false then broke[#broke + 1] = "R1" end
              if rec.r2 == false then broke[#broke + 1] = "R2" end
              if rec.r3 == false then broke[#broke + 1] = "R3" end
            end
            caption = ("%s: %s%s%s %.2f %.0fms"):format(e.name, rec.passes and "PASS" or "fail",
              #broke > 0 and (" " .. table.concat(broke, "+")) or "",
              rec.unseen and " unseen" or (rec.on_object and "" or " off-object"), rec.score or 0 / 0, rec.ms or 0 / 0)
          end
          -- No answer: nothing drawn (the point lies off the canvas).
          local shown = rec.feasible and { point_px = rec.point_px, angle_index = rec.angle_index,
            width_index = rec.width_index } or { point_px = { -10000, -10000 }, angle_index = 0, width_index = 0 }
          panels[#panels + 1] = xg.viz.grasp_overlay(scene, g.atlas, shown, nil, { scale = opt.overlay_scale,
            caption = caption })
        end
        bar:step()
      end
      if not opt.no_overlays then
        panels[#panels + 1] = scene:height_image({ max_mm = 80 })
        panels[#panels + 1] = scene:mask()
        xg.image.hconcat(panels):save(("%s/overlays/%s-%s.png"):format(out, xg.fs.safe_name(f.name),
          xg.fs.safe_name(g.name)))
      end
    end
  end
  bar:finish()
  local wall = xg.time.now() - t_start

  -- Figures per method and gripper, and per method over everything.
  local results = {}
  for _, e in ipairs(list) do
    local fit = cal.load_method(e.m.name, ctx)
    local per = { label = e.m.label, registry = e.m.name, reference = e.m.reference or nil, grippers = {} }
    local all = {}
    for _, g in ipairs(grippers) do
      local mine = {}
      for _, t in ipairs(trials) do
        if t.method == e.name and t.gripper == g.name then mine[#mine + 1] = t end
      end
      for _, t in ipairs(mine) do all[#all + 1] = t end
      per.grippers[g.name] = summarise(mine, fit)
    end
    per.overall = summarise(all, fit)
    per.calibration = fit and cal.path_for(e.m.name, ctx) or nil
    results[e.name] = per
  end

  -- The tables: passes per gripper, then every figure per method and gripper.
  local lines = {
    "# Real frames: rule-based success per method and gripper",
    "",
    ("%d frame(s) from `%s` x %d gripper(s); one grasp per method, frame and gripper from what a robot has "
      .. "(the masks only for the truth reference); passes = the grasp passes R1-R3 against the frame's own "
      .. "ground truth, reprojected with its depth into the %d px scene at %.2f mm/px.%s"):format(#files, opt.real,
      #grippers, opt.size_px, res_mm, opt.depth_only and " Depth only: the methods saw no colour." or ""),
    "",
    "## Passes (%)",
    "",
  }
  local head, sep = "| method |", "|---|"
  for _, g in ipairs(grippers) do head, sep = head .. " " .. g.name .. " |", sep .. "---:|" end
  lines[#lines + 1] = head .. " all | on object | feasible | median ms | ECE | unseen |"
  lines[#lines + 1] = sep .. "---:|---:|---:|---:|---:|---:|"
  for _, e in ipairs(list) do
    local r = results[e.name]
    local row = "| " .. e.name .. (e.m.reference and " *(reference)*" or "") .. " |"
    for _, g in ipairs(grippers) do row = row .. " " .. pct(r.grippers[g.name].pass_rate) .. " |" end
    local o = r.overall
    row = row .. (" %s | %s | %s | %s | %.3f | %d |"):format(pct(o.pass_rate), pct(o.on_object_rate),
      pct(o.feasible_rate), ms_text(o.ms_median), o.ece, o.unseen)
    lines[#lines + 1] = row
  end
  lines[#lines + 1] = ""
  lines[#lines + 1] = "## Per method and gripper"
  lines[#lines + 1] = ""
  lines[#lines + 1] = "| method | gripper | n | passes % | on object % | feasible % | median ms | ECE | unseen | near edge |"
  lines[#lines + 1] = "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  for _, e in ipairs(list) do
    for _, g in ipairs(grippers) do
      local s = results[e.name].grippers[g.name]
      lines[#lines + 1] = ("| %s | %s | %d | %s | %s | %s | %s | %.3f | %d | %d |"):format(e.name, g.name, s.n,
        pct(s.pass_rate), pct(s.on_object_rate), pct(s.feasible_rate), ms_text(s.ms_median), s.ece, s.unseen,
        s.near_edge)
    end
  end
  lines[#lines + 1] = ""
  lines[#lines + 1] = "## Why answers failed"
  lines[#lines + 1] = ""
  lines[#lines + 1] = "Of the answers that fail against the frames' masks, how many break each part of the rule (one answer "
    .. "can break several): R1 a fingertip on an object, R2 a finger whose path misses the target, R3 the contact "
    .. "centre more than 6 mm off the grasp point; no answer: the method said no grasp is feasible."
  lines[#lines + 1] = ""
  lines[#lines + 1] = "| method | answers failed | R1 collision | R2 contact | R3 stability | no answer |"
  lines[#lines + 1] = "|---|---:|---:|---:|---:|---:|"
  for _, e in ipairs(list) do
    local o = results[e.name].overall
    lines[#lines + 1] = ("| %s | %d | %d | %d | %d | %d |"):format(e.name, o.feasible - o.passes, o.fails_r1,
      o.fails_r2, o.fails_r3, o.n - o.feasible)
  end
  lines[#lines + 1] = ""
  lines[#lines + 1] = "## Frames"
  lines[#lines + 1] = ""
  lines[#lines + 1] = "| frame | ground truth | objects (image) | objects (scene) | measured pixels % | pose |"
  lines[#lines + 1] = "|---|---|---:|---:|---:|---|"
  for _, fr in ipairs(frames) do
    lines[#lines + 1] = ("| %s | %s%s | %d | %d | %s | %s |"):format(fr.name, fr.ground_truth,
      fr.ground_truth == "background" and (fr.colour and " (depth + colour)" or " (depth)") or "", fr.objects_image,
      fr.objects_scene, pct(fr.valid_fraction), fr.pose and "given" or "fitted plane")
  end
  lines[#lines + 1] = ""
  for _, e in ipairs(list) do lines[#lines + 1] = ("- %s: %s."):format(e.name, e.m.note) end
  lines[#lines + 1] = "- on object: the grasp centre lies on a ground-truth object pixel; feasible: the method gave a grasp "
    .. "(\"no feasible grasp\" fails); median ms: per grasp, the per-scene work counted in full for each gripper."
  lines[#lines + 1] = "- ECE: expected calibration error (10 bins) of the confidence against passes, over all frames and "
    .. "grippers (per gripper in the second table); the confidence is the calibrated score where the method has a "
    .. "calibration (report.json says which), else its score; no answer is confidence 0."
  lines[#lines + 1] = ("- unseen: answers whose centre is on a pixel without measured depth (or off the canvas), or within "
    .. "%d mm of a canvas edge whose pixels within %d mm of it are mostly unmeasured (the fingers reach into what the "
    .. "camera never saw); near edge: answers within %d mm of the canvas edge."):format(EDGE_MM, EDGE_MM, EDGE_MM)
  local errors = 0
  for _, t in ipairs(trials) do if t.error then errors = errors + 1 end end
  lines[#lines + 1] = ("- %d of %d trials raised an error and count as failures (report.json). Wall time %.0f s on %d "
    .. "thread(s)."):format(errors, #trials, wall, xg.time.threads())
  local md = table.concat(lines, "\n") .. "\n"

  local method_names = {}
  for _, e in ipairs(list) do method_names[#method_names + 1] = e.name end
  local gripper_names = {}
  for _, g in ipairs(grippers) do gripper_names[#gripper_names + 1] = g.name end
  xg.json.write(out .. "/report.json", {
    format = "xgrasp-eval-real", real = opt.real, methods = method_names, grippers = gripper_names,
    size_px = opt.size_px, mm_per_px = res_mm, edge_mm = EDGE_MM, depth_only = opt.depth_only or false,
    search_model = ctx.search_dir, awp_model = ctx.model_dir, frames = frames, results = results,
    trials = trials, wall_s = wall, threads = xg.time.threads(),
    search_settings = require("predictors").search_defaults,
  })
  cli.write_text(out .. "/table.md", md)
  io.write(md)
  print(("wrote     %s/report.json, table.md%s"):format(out, opt.no_overlays and "" or ", overlays/"))

  local missed = false
  for _, e in ipairs(list) do
    local f = floors[e.name]
    local got = results[e.name].overall.pass_rate
    if f and got < f then
      io.stderr:write(("xgrasp eval --real: %s passes %.1f%%, below the floor %.1f%%\n"):format(e.name, 100 * got, 100 * f))
      missed = true
    end
  end
  if missed then xg.exit(1) end
end
