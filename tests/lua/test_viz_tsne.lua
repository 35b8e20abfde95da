-- xgrasp viz tsne and the xg.viz.tsne / scatter / action_labels bindings on a tiny dataset.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

H.expect_run(0, "2 to make", "dataset", "--out", W .. "/ds", "--scenes", "2", "--grippers", "2f-v1",
  "--seed", "7")

-- The bindings: the rule's labels at a point agree with rule:check, the embeddings of two
-- points stack into one t-SNE, and the scatter draws them.
local model = xg.model.load(xg.home .. "/assets/models/default")
local gripper = xg.gripper.load("2f-v1")
local atlas = gripper:atlas({ res_mm = model:meta().mm_per_px })
local rule = xg.label.rule(atlas)
local scene = xg.scene.load(W .. "/ds/scenes/scene-000000")
local labels = xg.dataset.labels(W .. "/ds/scenes/scene-000000/labels-2f-v1.xgl")
local point
for _, p in ipairs(labels.points) do
  if p[4] > 0 then point = p break end
end
H.expect(point, "the tiny dataset has no feasible point")
local feasible, q = xg.viz.action_labels(rule, scene, point[1], point[2])
H.expect(#feasible == 864 and #q == 864, "action_labels: 864 entries each")
local count = 0
for a = 0, 863 do
  if feasible[a + 1] then count = count + 1 end
  H.expect((q[a + 1] > 0) == feasible[a + 1], "q > 0 exactly where feasible, action " .. a)
end
H.expect(count == point[4], ("action_labels: %d feasible, the label file says %d"):format(count, point[4]))
for _, a in ipairs({ 0, 100, 431, 863 }) do
  local c = rule:check(scene, point[1], point[2], a // 12, a % 12)
  H.expect(c.passes == feasible[a + 1], "action_labels disagrees with rule:check at action " .. a)
  H.expect(c.feasible_actions == count and math.type(c.target) == "integer" and c.target > 0,
    "rule:check: feasible_actions and target")
end
-- rule:check_all is the same in one call.
local all, all_q = rule:check_all(scene, point[1], point[2])
local all2 = rule:check_all(scene, { point[1], point[2] })
for a = 1, 864 do
  H.expect(all[a] == feasible[a] and all2[a] == feasible[a] and all_q[a] == q[a], "check_all = action_labels, " .. a)
end
C.fails_with("RuleAtlas:check_all: point", rule.check_all, rule, scene, -1, 0)

local e1 = model:embeddings(scene, point[1], point[2], atlas)
local e2 = model:embeddings(scene, { labels.points[1][1], labels.points[1][2] }, atlas)
local coords, info = xg.viz.tsne({ e1, e2 }, { iterations = 250, seed = 3 })
local rows, cols = coords:size()
H.expect(rows == 1728 and cols == 2, ("tsne: %d x %d, expected 1728 x 2"):format(rows, cols))
H.expect(info.kl > 0 and info.kl == info.kl, "tsne: KL " .. tostring(info.kl))
local again = xg.viz.tsne({ e1, e2 }, { iterations = 250, seed = 3 })
H.expect(again:get(17, 0) == coords:get(17, 0) and again:get(900, 1) == coords:get(900, 1),
  "tsne: not deterministic for a seed")
local c3 = xg.viz.tsne(e1, { dims = 3, iterations = 100, perplexity = 10 })
H.expect(select(2, c3:size()) == 3, "tsne: dims = 3 gives 3 columns")
local classes = {}
for a = 1, 864 do classes[a] = feasible[a] end
local img = xg.viz.scatter(c3, { classes = classes, class_names = { "infeasible", "feasible" },
  width = 400, height = 300, azimuth = 20, elevation = 40 })
H.expect(img:width() == 400 and img:height() == 300, "scatter: size")
local ok, err = pcall(xg.viz.scatter, c3, { classes = { true, false } })
H.expect(not ok and err:find("2 classes for 864 points", 1, true), tostring(err))
ok, err = pcall(xg.viz.tsne, e1, { perplexity = 300 })
H.expect(not ok and err:find("864 points are too few for perplexity 300 (need at least 902)", 1, true),
  tostring(err))
ok, err = pcall(xg.viz.tsne, { e1, "x" })
H.expect(not ok and err:find("element 2 of the list is a string", 1, true), tostring(err))
ok, err = pcall(xg.viz.scatter, coords, { dims = 3 })
H.expect(not ok and err:find("dims = 3 but the coordinates have 2 columns", 1, true), tostring(err))

-- The CLI: 2D by feasibility, 3D by q, with the CSV beside the image.
local out = H.expect_run(0, "1728 embeddings", "viz", "tsne", "--scenes", W .. "/ds", "--gripper",
  "2f-v1", "--points", "2", "--iterations", "300", "--out", W .. "/t2.png")
H.expect(out:find("csv%s+" .. W:gsub("%p", "%%%0") .. "/t2%.csv"), out)
local png = xg.image.load(W .. "/t2.png")
H.expect(png:width() == 800 and png:height() == 600, "t2.png: 800 x 600 expected")
local lines = 0
for line in io.lines(W .. "/t2.csv") do
  lines = lines + 1
  if lines == 1 then H.expect(line:find("^point,scene,u,v,action,angle_index,width_index,feasible,q,x,y$"), line) end
end
H.expect(lines == 1 + 1728, "t2.csv: " .. lines .. " lines")
H.expect_run(0, "2592 embeddings", "viz", "tsne", "--scenes", W .. "/ds/scenes/scene-000001",
  "--gripper", "2f-v1", "--points", "3", "--dims", "3", "--colour", "q", "--iterations", "200",
  "--width", "480", "--height", "360", "--out", W .. "/t3.png")
local png3 = xg.image.load(W .. "/t3.png")
H.expect(png3:width() == 480 and png3:height() == 360, "t3.png: 480 x 360 expected")

-- Bad input: too few embeddings for the perplexity (no image written), bad flags, help.
H.expect_run(1, "864 points are too few for perplexity 300 (need at least 902)", "viz", "tsne",
  "--scenes", W .. "/ds", "--gripper", "2f-v1", "--points", "1", "--perplexity", "300", "--out",
  W .. "/few.png")
H.expect(not xg.fs.exists(W .. "/few.png"), "a failed t-SNE left an image behind")
H.expect_run(2, "--colour must be feasible or q", "viz", "tsne", "--scenes", W .. "/ds", "--gripper",
  "2f-v1", "--colour", "red", "--out", W .. "/x.png")
H.expect_run(2, "does not exist", "viz", "tsne", "--scenes", W .. "/nothing", "--gripper", "2f-v1",
  "--out", W .. "/x.png")
H.expect_run(2, "--gripper is required", "viz", "tsne", "--scenes", W .. "/ds", "--out", W .. "/x.png")
H.expect_run(0, "Fig. 6", "viz", "tsne", "--help")
print("test_viz_tsne: ok")
