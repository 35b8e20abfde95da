-- The real tote seen by two cameras (../shared/real/arc-bin-cam0, arc-bin-cam1: one red tote,
-- 0.6 x 0.4 m, two posed RealSense frames) fused into one scene with workspace = "auto": the
-- scene covers the whole tote, and every object either camera saw (the frames' ground truth
-- from their background captures, carried per view) is in it. Passes with a note when the
-- frames are not beside the source tree.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

local real = os.getenv("XGRASP_REAL_DIR") or (xg.home .. "/../shared/real")
local names = { "arc-bin-cam0", "arc-bin-cam1" }
if not xg.fs.exists(real .. "/" .. names[1] .. "/camera.json") then
  print("skipped: no real frames in " .. real)
  return
end

local views = {}
for k, name in ipairs(names) do
  local d = real .. "/" .. name
  local f = { rgb = d .. "/rgb.png", depth = d .. "/depth.png", camera = d .. "/camera.json" }
  f.labels = xg.cloud.frame_labels({ rgb = f.rgb, depth = f.depth, camera = f.camera,
    background_depth = d .. "/background.depth.png", background_rgb = d .. "/background.color.png" })
  views[k] = f
end

local options = { workspace = "auto" }
for k, v in ipairs(views) do options[k] = v end
local fused = xg.scene.from_views(options)
local ws = fused:workspace()
-- The tote's floor is 0.6 x 0.4 m (its walls lean out a little): the whole of it, at 1.5 mm/px.
H.expect(ws.method == "auto" and ws.views == 2, xg.json.encode(ws))
H.expect(ws.width_mm > 560 and ws.width_mm < 680 and ws.height_mm > 370 and ws.height_mm < 460,
  xg.json.encode(ws))

-- Each view alone on the fused scene's grid: the objects that camera saw in the workspace, and
-- which pixels each covers.
local same = { workspace_mm = { ws.width_mm, ws.height_mm }, centre_mm = ws.centre_mm }
local function label_pixels(scene)
  local at = {}
  for _, o in ipairs(scene:objects()) do
    local m = scene:mask(o.label)
    local px = {}
    for v = 0, scene:height() - 1 do
      for u = 0, scene:width() - 1 do
        if m:get(u, v) > 0 then px[v * scene:width() + u] = true end
      end
    end
    at[o.label] = px
  end
  return at
end
local shown = {}
for _, o in ipairs(fused:objects()) do shown[o.label] = true end
local offset, seen, in_fused, per_view = 0, 0, 0, {}
local single = {}
for k, v in ipairs(views) do
  local s = xg.scene.from_rgbd({ rgb = v.rgb, depth = v.depth, camera = v.camera, labels = v.labels,
    workspace_mm = same.workspace_mm, centre_mm = same.centre_mm })
  single[k] = { offset = offset, pixels = label_pixels(s) }
  local n, m = 0, 0
  for label in pairs(single[k].pixels) do
    n = n + 1
    if shown[label + offset] then m = m + 1 end
  end
  per_view[k] = ("%s: %d of %d"):format(names[k], m, n)
  seen, in_fused = seen + n, in_fused + m
  offset = offset + v.labels:max()
end
-- One object seen by both cameras has a label in each: the same object where the two overlap
-- (intersection over the smaller above a third).
local parent = {}
local function find(x)
  while parent[x] and parent[x] ~= x do x = parent[x] end
  return x
end
local objects = {}
for k, s in ipairs(single) do
  for label in pairs(s.pixels) do
    parent[label + s.offset] = label + s.offset
    objects[#objects + 1] = label + s.offset
  end
end
for la, pa in pairs(single[1].pixels) do
  for lb, pb in pairs(single[2].pixels) do
    local na, nb, both = 0, 0, 0
    for p in pairs(pa) do
      na = na + 1
      if pb[p] then both = both + 1 end
    end
    for _ in pairs(pb) do nb = nb + 1 end
    if both > math.min(na, nb) / 3 then parent[find(lb + single[2].offset)] = find(la) end
  end
end
local physical, physical_in = {}, {}
for _, l in ipairs(objects) do
  physical[find(l)] = true
  if shown[l] then physical_in[find(l)] = true end
end
local n_physical, n_in = 0, 0
for r in pairs(physical) do
  n_physical = n_physical + 1
  if physical_in[r] then n_in = n_in + 1 end
end
print(("fused     %d x %d px (%.0f x %.0f mm), centre (%.1f, %.1f) mm"):format(ws.width_px, ws.height_px,
  ws.width_mm, ws.height_mm, ws.centre_mm[1], ws.centre_mm[2]))
print(("objects   per view in the fused scene: %s; distinct objects %d, in the fused scene %d"):format(
  table.concat(per_view, ", "), n_physical, n_in))
H.expect(seen > 0 and n_in == n_physical, ("objects seen %d (distinct %d), in the fused scene %d"):format(seen,
  n_physical, n_in))
print("ok")
