-- The workspace of a camera scene and several cameras fused into one (xg.scene.from_views,
-- `xgrasp predict --workspace auto | --workspace-mm W,H`, `--view` repeated): synthetic depth
-- frames of a 300 x 200 mm floor (a table 150 mm lower around it) with a box on it, seen by two
-- posed cameras from either side; grasp.json and scene.json record the workspace and the views.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local W = H.work

local W_FLOOR, H_FLOOR, TABLE_Z = 0.15, 0.10, -0.15          -- half extents, metres
local BOX = { x = 0.02, y = 0.01, hx = 0.025, hy = 0.02, h = 0.04 }
local K = { fx = 600, fy = 600, cx = 319.5, cy = 239.5, width = 640, height = 480 }

-- A camera at `eye` looking at `target` (x along world +x made perpendicular to the view), as a
-- row-major 4 x 4 world_from_camera.
local function look_at(eye, target)
  local z = { target[1] - eye[1], target[2] - eye[2], target[3] - eye[3] }
  local n = math.sqrt(z[1] ^ 2 + z[2] ^ 2 + z[3] ^ 2)
  z = { z[1] / n, z[2] / n, z[3] / n }
  local x = { 1 - z[1] * z[1], -z[1] * z[2], -z[1] * z[3] }
  n = math.sqrt(x[1] ^ 2 + x[2] ^ 2 + x[3] ^ 2)
  x = { x[1] / n, x[2] / n, x[3] / n }
  local y = { z[2] * x[3] - z[3] * x[2], z[3] * x[1] - z[1] * x[3], z[1] * x[2] - z[2] * x[1] }
  return { x[1], y[1], z[1], eye[1], x[2], y[2], z[2], eye[2], x[3], y[3], z[3], eye[3], 0, 0, 0, 1 }
end

-- Ray (o + t d) against the box: the entry distance or nil (slabs).
local function hit_box(o, d)
  local lo = { BOX.x - BOX.hx, BOX.y - BOX.hy, 0 }
  local hi = { BOX.x + BOX.hx, BOX.y + BOX.hy, BOX.h }
  local t0, t1 = 0, math.huge
  for a = 1, 3 do
    if math.abs(d[a]) < 1e-12 then
      if o[a] < lo[a] or o[a] > hi[a] then return nil end
    else
      local ta, tb = (lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]
      if ta > tb then ta, tb = tb, ta end
      t0, t1 = math.max(t0, ta), math.min(t1, tb)
      if t0 > t1 then return nil end
    end
  end
  return t0 > 0 and t0 or nil
end

-- Writes the view's 16-bit depth (0.1 mm units) as a binary PGM and its camera JSON (without the
-- pose when `posed` is false); returns the two paths.
local function render(name, pose, posed)
  local depth = W .. "/" .. name .. "-depth.pgm"
  local f = assert(io.open(depth, "wb"))
  f:write(("P5\n%d %d\n65535\n"):format(K.width, K.height))
  local o = { pose[4], pose[8], pose[12] }
  for v = 0, K.height - 1 do
    local row = {}
    for u = 0, K.width - 1 do
      local cx, cy = (u - K.cx) / K.fx, (v - K.cy) / K.fy
      -- t along d is the camera z (d is the rotated (cx, cy, 1)).
      local d = { pose[1] * cx + pose[2] * cy + pose[3], pose[5] * cx + pose[6] * cy + pose[7],
        pose[9] * cx + pose[10] * cy + pose[11] }
      local t = nil
      if d[3] < 0 then
        local t0 = -o[3] / d[3]
        local x, y = o[1] + t0 * d[1], o[2] + t0 * d[2]
        if math.abs(x) <= W_FLOOR and math.abs(y) <= H_FLOOR then t = t0 else t = (TABLE_Z - o[3]) / d[3] end
      end
      local tb = hit_box(o, d)
      if tb and (not t or tb < t) then t = tb end
      row[#row + 1] = string.pack(">I2", t and math.floor(t / 0.0001 + 0.5) or 0)
    end
    f:write(table.concat(row))
  end
  f:close()
  local camera = W .. "/" .. name .. "-camera.json"
  xg.json.write(camera, { fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy, width = K.width, height = K.height,
    depth_scale = 0.0001, world_from_camera = posed and pose or nil })
  return depth, camera
end

local depth1, camera1 = render("left", look_at({ 0.28, -0.02, 0.55 }, { 0.01, 0, 0 }), true)
local depth2, camera2 = render("right", look_at({ -0.27, 0.03, 0.55 }, { -0.01, 0, 0 }), true)
local depth3, camera3 = render("unposed", look_at({ -0.27, 0.03, 0.55 }, { -0.01, 0, 0 }), false)

-- The bindings: the auto workspace is the 300 x 200 mm floor (200 x 133 px at 1.5 mm/px), the
-- fused scene covers more than either view and records both.
local one = xg.scene.from_rgbd({ depth = depth1, camera = camera1, workspace = "auto" })
local ws = one:workspace()
H.expect(ws.method == "auto" and math.abs(ws.width_px - 200) <= 2 and math.abs(ws.height_px - 133) <= 2,
  xg.json.encode(ws))
H.expect(math.abs(ws.centre_mm[1]) < 3 and math.abs(ws.centre_mm[2]) < 3, xg.json.encode(ws))
H.expect(ws.views == 1 and ws.view_levelling == nil)
local plain = xg.scene.from_rgbd({ depth = depth1, camera = camera1 })
H.expect(plain:width() == 224 and plain:height() == 224 and plain:workspace().method == "grid")
local sized = xg.scene.from_rgbd({ depth = depth1, camera = camera1, workspace_mm = { 240, 150 }, centre_mm = { 5, -3 } })
H.expect(sized:width() == 160 and sized:height() == 100, sized:width() .. " x " .. sized:height())
H.expect(sized:workspace().method == "size" and sized:workspace().centre_mm[1] == 5)
local fused = xg.scene.from_views({ { depth = depth1, camera = camera1 }, { depth = depth2, camera = camera2 },
  workspace = "auto" })
local fw = fused:workspace()
H.expect(fw.views == 2 and #fw.view_levelling == 2, xg.json.encode(fw))
H.expect(math.abs(fw.width_px - 200) <= 2 and math.abs(fw.height_px - 133) <= 2, xg.json.encode(fw))
local function measured(s)
  local n = 0
  for v = 0, s:height() - 1 do
    for u = 0, s:width() - 1 do
      if s:height_mm(u, v) then n = n + 1 end
    end
  end
  return n
end
local same = { workspace_mm = { fw.width_mm, fw.height_mm }, centre_mm = fw.centre_mm }
local left = xg.scene.from_rgbd({ depth = depth1, camera = camera1, workspace_mm = same.workspace_mm, centre_mm = same.centre_mm })
H.expect(measured(fused) > measured(left), measured(fused) .. " vs " .. measured(left))
local ok, err = pcall(xg.scene.from_views, { { depth = depth1, camera = camera1 }, { depth = depth3, camera = camera3 } })
H.expect(not ok and tostring(err):find("views without world_from_camera cannot be fused: view 2 of 2", 1, true)
  and tostring(err):find("unposed-camera.json", 1, true), tostring(err))
ok, err = pcall(xg.scene.from_rgbd, { depth = depth1, camera = camera1, workspace = "all" })
H.expect(not ok and tostring(err):find('workspace must be "auto"', 1, true), tostring(err))
ok, err = pcall(xg.scene.from_rgbd, { depth = depth1, camera = camera1, workspace_mm = { 100 } })
H.expect(not ok and tostring(err):find("workspace_mm must be two numbers", 1, true), tostring(err))

-- predict --workspace-mm: grasp.json and scene.json record the size asked.
H.expect_run(0, "grasp", "predict", "--depth", depth1, "--camera", camera1, "--workspace-mm", "300,210",
  "--gripper", "wsg50", "--out", W .. "/sized")
local g = xg.json.read(W .. "/sized/grasp.json")
H.expect(g.workspace and g.workspace.method == "size" and g.workspace.width_px == 200 and g.workspace.height_px == 140,
  xg.json.encode(g.workspace))
H.expect(g.workspace.width_mm == 300 and g.workspace.height_mm == 210 and g.views == nil)
local sj = xg.json.read(W .. "/sized/scene/scene.json")
H.expect(sj.workspace.method == "size" and sj.workspace.width_px == 200 and sj.width_px == 200)

-- predict with two --view arguments and --workspace auto: one scene, both views recorded.
H.expect_run(0, "grasp", "predict", "--view", "depth=" .. depth1 .. ",camera=" .. camera1,
  "--view", "depth=" .. depth2 .. ",camera=" .. camera2, "--workspace", "auto", "--gripper", "wsg50",
  "--out", W .. "/fused")
g = xg.json.read(W .. "/fused/grasp.json")
H.expect(g.feasible and g.workspace.method == "auto" and g.workspace.views == 2, xg.json.encode(g.workspace))
H.expect(#g.views == 2 and g.views[1].depth == depth1 and g.views[2].camera == camera2, xg.json.encode(g.views))
sj = xg.json.read(W .. "/fused/scene/scene.json")
H.expect(sj.workspace.views == 2 and #sj.workspace.view_levelling == 2, xg.json.encode(sj.workspace))

-- Camera input without a workspace option: the search's scene is the auto workspace (the floor,
-- 200 x 133 px), awp's the 224 px square, and --workspace square asks for the square.
H.expect_run(0, "grasp", "predict", "--depth", depth1, "--camera", camera1, "--gripper", "wsg50", "--out", W .. "/default")
g = xg.json.read(W .. "/default/grasp.json")
H.expect(g.workspace.method == "auto" and g.workspace.width_px == ws.width_px and g.workspace.height_px == ws.height_px,
  xg.json.encode(g.workspace))
H.expect_run(0, "grasp", "predict", "--depth", depth1, "--camera", camera1, "--gripper", "wsg50", "--method", "awp",
  "--out", W .. "/default-awp")
g = xg.json.read(W .. "/default-awp/grasp.json")
H.expect(g.workspace.method == "grid" and g.workspace.width_px == 224 and g.workspace.height_px == 224,
  xg.json.encode(g.workspace))
H.expect_run(0, "grasp", "predict", "--depth", depth1, "--camera", camera1, "--gripper", "wsg50", "--workspace", "square",
  "--centre-mm", "10,-5", "--out", W .. "/square")
g = xg.json.read(W .. "/square/grasp.json")
H.expect(g.workspace.method == "grid" and g.workspace.width_px == 224 and g.workspace.centre_mm[1] == 10,
  xg.json.encode(g.workspace))
-- A pose 0.4 m too high: nothing lies within 10 mm of its floor, so no workspace can be fitted.
-- By default that is the 224 px square with a warning; asked for, an error.
local high = {}
for k, x in ipairs(look_at({ 0.28, -0.02, 0.55 }, { 0.01, 0, 0 })) do high[k] = x end
high[12] = high[12] + 0.4
local camera_high = W .. "/high-camera.json"
xg.json.write(camera_high, { fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy, width = K.width, height = K.height,
  depth_scale = 0.0001, world_from_camera = high })
local code, _, err = H.run("predict", "--depth", depth1, "--camera", camera_high, "--gripper", "wsg50", "--out", W .. "/high")
H.expect(code == 0 or code == 3, ("predict on a frame without a support region: exit %s\n%s"):format(tostring(code), err))
H.expect(err:find("the workspace could not be fitted to the support", 1, true) and err:find("224 px square", 1, true), err)
g = xg.json.read(W .. "/high/grasp.json")
H.expect(g.workspace.method == "grid" and g.workspace.width_px == 224, xg.json.encode(g.workspace))
H.expect_run(1, "workspace auto: no support region", "predict", "--depth", depth1, "--camera", camera_high,
  "--workspace", "auto", "--gripper", "wsg50", "--out", W .. "/high-asked")

-- Errors: one message each, naming the problem.
H.expect_run(1, "views without world_from_camera cannot be fused", "predict",
  "--view", "depth=" .. depth1 .. ",camera=" .. camera1, "--view", "depth=" .. depth3 .. ",camera=" .. camera3,
  "--gripper", "wsg50", "--out", W .. "/bad1")
H.expect_run(2, "--method awp needs a 224 x 224 px scene", "predict", "--depth", depth1, "--camera", camera1,
  "--workspace", "auto", "--method", "awp", "--gripper", "wsg50", "--out", W .. "/bad2")
H.expect_run(2, "give --workspace auto or --workspace-mm W,H, not both", "predict", "--depth", depth1,
  "--camera", camera1, "--workspace", "auto", "--workspace-mm", "300,200", "--gripper", "wsg50", "--out", W .. "/bad3")
H.expect_run(2, "apply to camera inputs", "predict", "--synthetic", "--workspace", "auto", "--gripper", "wsg50",
  "--out", W .. "/bad4")
H.expect_run(2, "--workspace-mm must be two positive numbers", "predict", "--depth", depth1, "--camera", camera1,
  "--workspace-mm", "300", "--gripper", "wsg50", "--out", W .. "/bad5")
H.expect_run(2, "--view 1 needs depth=FILE and camera=FILE", "predict", "--view", "rgb=" .. depth1,
  "--gripper", "wsg50", "--out", W .. "/bad6")
H.expect_run(1, "workspace size: the size asked is", "predict", "--depth", depth1, "--camera", camera1,
  "--workspace-mm", "9000,300", "--gripper", "wsg50", "--out", W .. "/bad7")
print("ok")
