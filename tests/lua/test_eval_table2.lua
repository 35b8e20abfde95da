-- `xgrasp eval --table 2` on a tiny experiment: the dispatcher, results.json, the markdown table.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

-- The dispatcher: usage without --table, unknown tables and methods are errors.
H.expect_run(2, "tables: 1, 2", "eval")
H.expect_run(0, "usage: xgrasp eval --table N", "eval", "--help")
H.expect_run(2, "no table '9'", "eval", "--table", "9", "--out", H.work .. "/x")
H.expect_run(2, "--methods: unknown method 'nope' (available: search, awp, centroid_awp, grconvnet, grconvnet_awp, analytic_pcl, truth; also search_score)", "eval",
  "--table", "2", "--methods", "awp,nope", "--out", H.work .. "/x")
-- The previous release's names still work, with a warning naming the new one.
H.expect_run(2, "method 'xgrasp' is now 'awp'", "eval", "--table", "2", "--methods", "xgrasp,nope", "--out", H.work .. "/x")
H.expect_run(0, "--attempts", "eval", "--table", "2", "--help")

-- Two objects (one simple, one complex), one pose each, one gripper, every method (the default).
local out = H.work .. "/t2"
local text = H.expect_run(0, "| wsg50 |", "eval", "--table", "2", "--objects", "2", "--simple", "1",
  "--attempts", "1", "--clutter", "0", "--grippers", "wsg50", "--out", out)
H.expect(text:find("awp (GPP + AWP) Simple", 1, true) and text:find("search (scene network + rule) Total", 1, true) and text:find("truth (GT masks) Total", 1, true), text)
H.expect(text:find("centroid_awp (Centroid + AWP) Total", 1, true) and text:find("analytic_pcl (PCL masks) Total", 1, true), text)
H.expect(text:find("grconvnet (GR-ConvNet) Total", 1, true) and text:find("grconvnet_awp (GR-ConvNet + AWP) Total", 1, true), text)
local md = assert(io.open(out .. "/table2.md")):read("a")
H.expect(md:find("| **all** |", 1, true), md)
H.expect(md:find("analytic_pcl %(PCL masks%): .- Median [%d.]+ ms per grasp"), md)
local r = xg.json.read(out .. "/results.json")
H.expect(r.format == "xgrasp-eval-table2" and r.objects == 2 and r.simple == 1 and r.complex == 1, "header")
H.expect(#r.trials == 14, "2 objects x 1 pose x 1 gripper x 7 methods = 14 trials, got " .. #r.trials)
local kinds, per_method = {}, {}
for _, t in ipairs(r.trials) do
  H.expect(t.gripper == "wsg50", "trial gripper")
  per_method[t.method] = (per_method[t.method] or 0) + 1
  H.expect(type(t.success) == "boolean" and type(t.outcome) == "string", "trial outcome")
  H.expect(t.error == nil, "trial error: " .. tostring(t.error))
  local u, v = t.grasp.point_px[1], t.grasp.point_px[2]
  H.expect(u >= 0 and v >= 0 and u < 224 and v < 224, "grasp point inside the scene")
  H.expect(t.grasp.angle_index >= 0 and t.grasp.angle_index < 72 and t.grasp.width_index >= 0
    and t.grasp.width_index < 12, "action inside 72 x 12")
  H.expect(type(t.ms) == "number" and t.ms > 0, "grasp time recorded")
  kinds[t.complex and "complex" or "simple"] = true
end
for _, m in ipairs({ "search", "awp", "centroid_awp", "grconvnet", "grconvnet_awp", "analytic_pcl", "truth" }) do
  H.expect(per_method[m] == 2, ("method %s: %s trials, expected 2"):format(m, tostring(per_method[m])))
end
H.expect(kinds.simple and kinds.complex, "both kinds of object")
local s = r.summary.wsg50
H.expect(s.awp.simple_n == 1 and s.truth.complex_n == 1 and s.analytic_pcl.simple_n == 1, "summary counts")
for _, m in ipairs({ "awp", "centroid_awp", "analytic_pcl", "truth" }) do
  H.expect(s[m].total >= 0 and s[m].total <= 1, "rates")
end

-- Resume: a rerun with the same options reads every finished (gripper, method) part back; a lost
-- part (an interrupted run) is redone alone; other options redo everything.
local again = H.expect_run(0, "resumed   7 of 7", "eval", "--table", "2", "--objects", "2", "--simple", "1",
  "--attempts", "1", "--clutter", "0", "--grippers", "wsg50", "--out", out)
local r_again = xg.json.read(out .. "/results.json")
H.expect(#r_again.trials == #r.trials, "resumed trial count")
for k, t in ipairs(r.trials) do
  local u = r_again.trials[k]
  H.expect(u.method == t.method and u.success == t.success and u.ms == t.ms, "resumed trial " .. k)
end
H.expect(again:find("| wsg50 |", 1, true), again)
H.expect(again:find("7 of 7 (gripper, method) parts resumed from an earlier run; all parts together took", 1, true), again)
os.remove(out .. "/parts/wsg50__truth.json")
H.expect_run(0, "resumed   6 of 7", "eval", "--table", "2", "--objects", "2", "--simple", "1",
  "--attempts", "1", "--clutter", "0", "--grippers", "wsg50", "--out", out)
H.expect(xg.fs.exists(out .. "/parts/wsg50__truth.json"), "the lost part is written again")
local code, fresh = H.run("eval", "--table", "2", "--objects", "2", "--simple", "1", "--attempts", "1",
  "--clutter", "0", "--grippers", "wsg50", "--force-n", "30", "--methods", "truth", "--out", out)
H.expect(code == 0 and not fresh:find("resumed", 1, true), "other options start afresh:\n" .. fresh)
H.expect(xg.json.read(out .. "/results.json").force_n == 30, "the new run's results")

-- --methods picks a subset, in the given order.
local out2 = H.work .. "/t2b"
H.expect_run(0, "| wsg50 |", "eval", "--table", "2", "--objects", "1", "--simple", "1", "--attempts", "1",
  "--clutter", "0", "--grippers", "wsg50", "--methods", "analytic_pcl", "--out", out2)
local r2 = xg.json.read(out2 .. "/results.json")
H.expect(#r2.trials == 1 and r2.trials[1].method == "analytic_pcl" and r2.methods[1] == "analytic_pcl", "subset")
-- --meshes: the user's mesh files join the objects as their own kind (a Meshes column); bad
-- files and missing units are errors naming the file, before any work.
local mesh_dir = H.work .. "/meshes"
xg.fs.mkdir(mesh_dir)
local function box_obj(path, a, b, c)  -- an a x b x c box in the file's units
  local f = assert(io.open(path, "w"))
  for _, x in ipairs({ 0, a }) do for _, y in ipairs({ 0, b }) do for _, z in ipairs({ 0, c }) do
    f:write(("v %g %g %g\n"):format(x, y, z))
  end end end
  for _, q in ipairs({ { 1, 3, 4, 2 }, { 5, 6, 8, 7 }, { 1, 2, 6, 5 }, { 3, 7, 8, 4 }, { 1, 5, 7, 3 }, { 2, 4, 8, 6 } }) do
    f:write(("f %d %d %d\nf %d %d %d\n"):format(q[1], q[2], q[3], q[1], q[3], q[4]))
  end
  f:close()
end
box_obj(mesh_dir .. "/bar.obj", 70, 18, 18)
box_obj(mesh_dir .. "/block.obj", 40, 30, 25)
local notes = assert(io.open(mesh_dir .. "/README.txt", "w"))
notes:write("not a mesh\n")
notes:close()
local out3 = H.work .. "/t2m"
local mt = H.expect_run(0, "truth (GT masks) Meshes", "eval", "--table", "2", "--objects", "0", "--attempts", "2", "--clutter", "0",
  "--grippers", "wsg50", "--methods", "truth", "--meshes", mesh_dir, "--units", "mm", "--out", out3)
H.expect(mt:find("2 of your meshes", 1, true), mt)
local r3 = xg.json.read(out3 .. "/results.json")
H.expect(#r3.trials == 4 and #r3.meshes == 2 and r3.meshes[1] == "bar.obj" and r3.units == "mm", "2 meshes x 2 poses")
for _, t in ipairs(r3.trials) do
  H.expect(t.kind == "mesh" and (t.mesh == "bar.obj" or t.mesh == "block.obj"), "a mesh trial: " .. tostring(t.mesh))
  H.expect(t.error == nil, "mesh trial error: " .. tostring(t.error))
end
H.expect(r3.summary.wsg50.truth.mesh_n == 4 and r3.summary.wsg50.truth.simple_n == 0, "mesh counts")
-- A 70 mm bar read as metres is 70 m across: refused, naming the file and the likely unit.
H.expect_run(2, "is the file in mm?", "eval", "--table", "2", "--objects", "0", "--grippers", "wsg50",
  "--methods", "truth", "--meshes", mesh_dir, "--units", "m", "--out", out3)
H.expect_run(2, "--units mm|cm|m is required for", "eval", "--table", "2", "--objects", "0", "--grippers", "wsg50",
  "--methods", "truth", "--meshes", mesh_dir, "--out", out3)
local bad_dir = H.work .. "/bad-meshes"
xg.fs.mkdir(bad_dir)
local bad = assert(io.open(bad_dir .. "/broken.stl", "w"))
bad:write("solid x\nfacet normal 0 0 1\n outer loop\n vertex 1 2\nendsolid\n")
bad:close()
H.expect_run(2, "broken.stl", "eval", "--table", "2", "--objects", "0", "--grippers", "wsg50", "--methods", "truth",
  "--meshes", bad_dir, "--units", "mm", "--out", out3)
H.expect_run(2, "no mesh file", "eval", "--table", "2", "--objects", "0", "--grippers", "wsg50", "--methods", "truth",
  "--meshes", H.work .. "/t2b", "--units", "mm", "--out", out3)
H.expect_run(2, "--objects 0 needs --meshes", "eval", "--table", "2", "--objects", "0", "--grippers", "wsg50",
  "--methods", "truth", "--out", out3)
H.expect_run(2, "--units belongs to --meshes", "eval", "--table", "2", "--objects", "1", "--grippers", "wsg50",
  "--methods", "truth", "--units", "mm", "--out", out3)
-- --clutter: scenes of 2-5 objects, a column of their own; a trial there records how far the
-- other objects moved, and one that moved them more than --disturb-mm fails.
local out4 = H.work .. "/t2c"
local ct = H.expect_run(0, "truth (GT masks) Clutter", "eval", "--table", "2", "--objects", "1", "--simple", "1",
  "--attempts", "1", "--clutter", "2", "--grippers", "wsg50", "--methods", "truth", "--out", out4)
H.expect(ct:find("Clutter (not in Total): 2 scenes", 1, true), ct)
local r4 = xg.json.read(out4 .. "/results.json")
H.expect(#r4.trials == 3 and r4.clutter == 2 and r4.disturb_mm == 20, "1 single + 2 clutter trials")
local clutter_trials = 0
for _, t in ipairs(r4.trials) do
  if t.kind == "clutter" then
    clutter_trials = clutter_trials + 1
    H.expect(t.family == "clutter" and t.object:find("^clutter%-"), "clutter trial names its scene: " .. tostring(t.object))
    if not t.none and not t.error then
      H.expect(t.others >= 1 and t.others <= 4, "2-5 objects: others " .. tostring(t.others))
      H.expect(type(t.others_moved_mm) == "number" and t.others_moved_mm >= 0, "others_moved_mm")
      H.expect(not (t.success and t.others_moved_mm > 20), "a success left the others in place")
    end
  end
end
H.expect(clutter_trials == 2, "two clutter trials")
H.expect(r4.summary.wsg50.truth.clutter_n == 2 and r4.summary.wsg50.truth.simple_n == 1, "clutter counts apart")
-- search_score (asked for by name): the search ranked by its score alone (no lift ranking); it
-- answers like the search and runs in the same trials.
local out5 = H.work .. "/t2l"
H.expect_run(0, "search_score (search ranked by its score alone) Total", "eval", "--table", "2", "--objects", "2",
  "--simple", "1", "--attempts", "1", "--clutter", "0", "--grippers", "robotiq_3f", "--methods", "search,search_score",
  "--out", out5)
local r5 = xg.json.read(out5 .. "/results.json")
H.expect(#r5.trials == 4, "2 objects x 2 methods")
for _, t in ipairs(r5.trials) do H.expect(t.error == nil and type(t.success) == "boolean", "search_score trial") end
print("test_eval_table2: ok")
