-- The default predictor (search) end to end: the shipped scene network, the exact rule search,
-- grasp.json with distinct candidates that pass the rule on the true masks, one scene pass for
-- several grippers, and "no feasible grasp" as exit status 3 on an empty table.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

-- Lua API: one analysis, several grippers; every candidate passes the rule on the true masks.
local p = xg.predictor.load({ model = xg.home .. "/assets/models/scene" })
C.eq(p:method(), "search", "method")
local scene = xg.scene.synthetic({ split = "test", seed = 4321, camera = false })
local a = p:analyse(scene)
local inst, n = a:instances()
H.expect(n >= 1 and n <= 6, "instances found: " .. tostring(n))
H.expect(inst:width() == 224, "instance image at scene size")
for _, name in ipairs({ "wsg50", "robotiq_3f", "delto_dg4f" }) do
  local atlas = xg.gripper.load(name):atlas({ res_mm = 1.5 })
  local rule = xg.label.rule(atlas)
  local g = p:predict(scene, atlas, { top_k = 4, analysis = a })
  H.expect(g.feasible, name .. ": a feasible grasp")
  C.eq(g.timing_ms.scene, a:ms(), name .. ": the scene pass is the analysis'")
  H.expect(#g.candidates >= 1 and #g.candidates <= 4, name .. ": candidates")
  for k, c in ipairs(g.candidates) do
    H.expect(c.robustness > 0 and c.robustness <= 1, "robustness in (0, 1]")
    for j = 1, k - 1 do
      local o = g.candidates[j]
      local d = math.sqrt((c.point_px[1] - o.point_px[1]) ^ 2 + (c.point_px[2] - o.point_px[2]) ^ 2)
      local da = math.abs(c.angle_index - o.angle_index) % 72
      da = math.min(da, 72 - da)
      H.expect(d > 6 or da * 5 >= 30, name .. ": candidates are distinct")
    end
  end
  -- What the predictor saw is what the rule judges: on this clean scene the best grasp passes.
  H.expect(rule:check(scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index).passes,
    name .. ": the best grasp passes the rule on the true masks")
end
-- The learned objects agree with the heights of a render: the check reports it and keeps them.
do
  local atlas = xg.gripper.load("wsg50"):atlas({ res_mm = 1.5 })
  local g = p:predict(scene, atlas, { analysis = a })
  H.expect(g.agreement and g.agreement > 0.9, "render: agreement with the heights " .. tostring(g.agreement))
  C.eq(g.geometry_fallback, false, "render: no geometry fallback")
  local off = p:predict(scene, atlas, { analysis = a, geometry_check = false })
  H.expect(off.agreement == nil and off.geometry_fallback == nil, "geometry_check = false: no agreement")
  -- Another scene's objects: they disagree with these heights, so the search runs on the height
  -- segmentation, says so, finds the objects there and the scores carry the agreement.
  local other = xg.scene.synthetic({ split = "test", seed = 4322, camera = false })
  local geo, _, labels = p:predict(scene, atlas, { analysis = p:analyse(other) })
  H.expect(geo.agreement < 0.75, "another scene's objects: agreement " .. tostring(geo.agreement))
  C.eq(geo.geometry_fallback, true, "another scene's objects: geometry fallback")
  -- The labels returned are the height segmentation's: on a render's flat support at the fixed
  -- 5 mm, and the grasp's target is one of them.
  C.eq(geo.segment_height_mm, 5, "render: the fixed segmentation height")
  H.expect(labels and labels:width() == scene:width(), "predict returns the labels it searched")
  C.eq(labels:get(geo.point_px[1], geo.point_px[2]) ~= 0, true, "the grasp centre is on a searched instance")
  C.eq(labels:max(), geo.instances, "labels 1..instances")
  local _, _, mine = p:predict(scene, atlas, { analysis = a })
  C.eq(mine:max(), select(2, a:instances()), "without a fallback: the analysis' own instances")
  local ok4, err4 = pcall(p.predict, p, scene, atlas, { support_quantile = -0.5 })
  H.expect(not ok4 and tostring(err4):find("support_quantile must be in [0, 1]", 1, true), "support_quantile checked")
  H.expect(geo.feasible, "the height segmentation has a grasp")
  H.expect(geo.score <= geo.agreement + 1e-6, "fallback scores times the agreement")
  H.expect(xg.label.rule(atlas):check(scene, geo.point_px[1], geo.point_px[2], geo.angle_index,
    geo.width_index).passes, "the fallback's grasp passes the rule on the true masks")
  local ok2, err2 = pcall(p.predict, p, scene, atlas, { unseen_is_object = false })
  H.expect(not ok2 and tostring(err2):find("unseen_is_object = false is not supported", 1, true),
    "unseen_is_object = false refused: " .. tostring(err2))
  local ok3, err3 = pcall(p.predict, p, scene, atlas, { min_agreement = 2 })
  H.expect(not ok3 and tostring(err3):find("min_agreement must be in [0, 1]", 1, true), "min_agreement checked")
end
-- The truth predictor needs masks; unknown methods are refused.
local ok, err = pcall(xg.predictor.load, { method = "guess" })
H.expect(not ok and tostring(err):find("unknown method 'guess'", 1, true), "unknown method refused")

-- CLI: grasp.json of the default method.
H.expect_run(0, "scene", "scene", "--synthetic", "--seed", "77", "--out", W .. "/scene")
H.expect_run(0, "grasp.json", "predict", "--scene", W .. "/scene", "--gripper", "robotiq_3f", "--top-k", "3",
  "--out", W .. "/p")
local g = xg.json.read(W .. "/p/grasp.json")
C.eq(g.method, "search", "grasp.method")
C.eq(g.feasible, true, "grasp.feasible")
C.eq(g.geometry_fallback, false, "grasp.json: geometry_fallback")
H.expect(type(g.agreement) == "number", "grasp.json: agreement")
C.eq(g.settings.method, "search", "settings recorded")
H.expect(#g.candidates >= 1, "candidates listed")
H.expect(xg.fs.exists(W .. "/p/overlay.png"), "overlay written")

-- A real frame (../shared/real): never a grasp centre on an unmeasured pixel; grasp.json records
-- the check against the heights, and a fallback to the height segmentation comes with a warning.
local real = xg.home .. "/../shared/real/arc-bin-cam0"
if xg.fs.exists(real .. "/depth.png") then
  local code, out, err = H.run("predict", "--rgb", real .. "/rgb.png", "--depth", real .. "/depth.png",
    "--intrinsics", real .. "/camera.json", "--gripper", "wsg50", "--out", W .. "/real")
  H.expect(code == 0 or code == 3, "real frame: exit " .. tostring(code) .. "\n" .. out .. err)
  local rg = xg.json.read(W .. "/real/grasp.json")
  H.expect(type(rg.agreement) == "number", "real frame: agreement recorded")
  C.eq(err:find("warning: the scene network's objects disagree", 1, true) ~= nil, rg.geometry_fallback == true,
    "real frame: a warning exactly when it fell back")
  if rg.feasible then
    local rs = xg.scene.load(W .. "/real/scene")
    H.expect(rs:height_mm(rg.point_px[1], rg.point_px[2]) ~= nil, "real frame: the grasp centre is measured")
  end
end

-- An empty table as a point cloud: no object, so no grasp: exit 3 and "feasible": false.
local f = assert(io.open(W .. "/table.pcd", "w"))
local pts = {}
for y = -40, 40 do
  for x = -40, 40 do pts[#pts + 1] = ("%.4f %.4f %.4f"):format(x * 0.005, y * 0.005, 0.6 + 0.0002 * x) end
end
f:write("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " .. #pts .. "\nHEIGHT 1\n" ..
  "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " .. #pts .. "\nDATA ascii\n" .. table.concat(pts, "\n") .. "\n")
f:close()
H.expect_run(3, "no object pixels", "predict", "--cloud", W .. "/table.pcd", "--gripper", "wsg50", "--out", W .. "/e")
local e = xg.json.read(W .. "/e/grasp.json")
C.eq(e.feasible, false, "empty scene: feasible false")
H.expect(e.point_px == nil, "empty scene: no point")

-- Evaluate: both views, the report's shape.
H.expect_run(0, "view camera", "evaluate", "--views", "canonical,camera", "--scenes", "2", "--seed", "31",
  "--grippers", "wsg50,dh3", "--out", W .. "/R.json")
local r = xg.json.read(W .. "/R.json")
for _, v in ipairs({ "canonical", "camera" }) do
  H.expect(type(r.views[v].overall) == "number", v .. ": overall")
  for _, name in ipairs({ "wsg50", "dh3" }) do
    local row = r.views[v].grippers[name]
    C.eq(row.n, 2, v .. " " .. name .. ": n")
    for _, k in ipairs({ "sr", "point_ok", "chance", "ms_median", "bound" }) do
      H.expect(type(row[k]) == "number", v .. " " .. name .. ": " .. k)
    end
    H.expect(row.bound >= row.sr - 1e-9, "the bound is an upper bound")
  end
end
H.expect_run(2, "unknown view", "evaluate", "--views", "side", "--scenes", "1")
