-- xgrasp viz NAME end to end with the shipped model: every image is written with the size its
-- layout implies, grasps come from the model, a grasp.json or the command line, and bad input
-- (unknown image, bad point, not a PNG, an unwritable path, a broken CSV or results file) fails
-- with a message and a non-zero exit, writing nothing.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

H.expect_run(0, nil, "scene", "--synthetic", "--seed", "11", "--out", W .. "/scene")
local scene = { "--scene", W .. "/scene" }
local function viz(name, ...)
  local args = { "viz", name }
  for _, a in ipairs({ ... }) do args[#args + 1] = a end
  return table.unpack(args)
end
local function size(path)
  local img = xg.image.load(path)
  return img:width(), img:height()
end

-- The list of images and their help.
local out = H.expect_run(0, "images:", "viz", "--help")
for _, name in ipairs({ "heatmap", "footprints", "scoremap", "action", "atlas", "losses", "results" }) do
  C.contains(out, name, "viz --help lists " .. name)
end
H.expect_run(0, "colour bar", viz("heatmap", "--help"))
H.expect_run(2, "unknown image 'nope'", viz("nope"))

-- Heatmap: the scene at scale 2 plus the 72 px colour bar and a title band.
H.expect_run(0, "wrote", viz("heatmap", scene[1], scene[2], "--gripper", "wsg50", "--out", W .. "/heat.png"))
local w, h = size(W .. "/heat.png")
C.eq(w, 224 * 2 + 72, "heatmap width")
C.eq(h, 224 * 2 + 26, "heatmap height")

-- Footprints: predicted, then from the grasp.json predict wrote, then from the command line.
H.expect_run(0, "wrote", viz("footprints", scene[1], scene[2], "--gripper", "robotiq_3f", "--out", W .. "/fp.png"))
w, h = size(W .. "/fp.png")
C.eq(w, 224 * 3, "footprints width")
C.eq(h, 224 * 3 + 26, "footprints height (one caption line)")
H.expect_run(0, nil, "predict", scene[1], scene[2], "--gripper", "delto_dg4f", "--out", W .. "/pred")
local grasp = xg.json.read(W .. "/pred/grasp.json")
out = H.expect_run(0, "wrote", viz("footprints", scene[1], scene[2], "--gripper", "delto_dg4f", "--grasp",
  W .. "/pred/grasp.json", "--crop", "60", "--out", W .. "/fp4.png"))
C.contains(out, ("(%d, %d)"):format(grasp.point_px[1], grasp.point_px[2]), "the grasp.json's point is drawn")
w, h = size(W .. "/fp4.png")
C.eq(w, 60 * 3, "cropped footprints width")
C.eq(h, 60 * 3 + 48, "a narrow image gets its caption on two lines")
out = H.expect_run(0, "90 deg  width 5", viz("footprints", scene[1], scene[2], "--gripper", "wsg50", "--point",
  "100,120", "--angle-index", "18", "--width-index", "5", "--out", W .. "/fp2.png"))
H.expect_run(2, "--point needs --angle-index", viz("footprints", scene[1], scene[2], "--gripper", "wsg50",
  "--point", "100,120", "--out", W .. "/x.png"))
H.expect_run(2, "--point must be U,V", viz("footprints", scene[1], scene[2], "--gripper", "wsg50",
  "--point", "100;120", "--angle-index", "1", "--width-index", "1", "--out", W .. "/x.png"))

-- Score map: 72 x 8 px wide grid, the rule's accepted actions counted on a labelled scene.
out = H.expect_run(0, "of 864 actions pass the rule", viz("scoremap", scene[1], scene[2], "--gripper", "wsg50",
  "--out", W .. "/score.png"))
w, h = size(W .. "/score.png")
C.eq(w, 64 + 72 * 8 + 12 + 72, "score map width")
C.eq(h, 34 + 12 * 16 + 44, "score map height")

-- One action with the rule's verdict; the atlas contact sheet.
out = H.expect_run(0, "rule:", viz("action", scene[1], scene[2], "--gripper", "franka", "--point", "112,112",
  "--angle-index", "0", "--width-index", "11", "--out", W .. "/action.png"))
H.expect_run(2, "outside the 224 x 224 scene", viz("action", scene[1], scene[2], "--gripper", "franka", "--point",
  "500,5", "--angle-index", "0", "--width-index", "11", "--out", W .. "/bad.png"))
H.expect_run(0, "wrote", viz("atlas", "--gripper", "dh3", "--angle-stride", "18", "--out", W .. "/atlas.png"))

-- Loss curves of the shipped model; a broken CSV.
H.expect_run(0, "curves", viz("losses", "--out", W .. "/losses.png"))
C.write(W .. "/bad.csv", "epoch,gpp_train\n1,0.5\n2\n")
H.expect_run(2, "line 3", viz("losses", "--csv", W .. "/bad.csv", "--out", W .. "/l2.png"))
C.write(W .. "/notcsv.csv", "hello\n")
H.expect_run(2, "not a losses.csv", viz("losses", "--csv", W .. "/notcsv.csv", "--out", W .. "/l3.png"))

-- Results: two methods over two grippers -> scatter (Fig. 7) and bars.
xg.json.write(W .. "/results.json", {
  xgrasp = { wsg50 = { sr = 0.9, n = 30, ms_mean = 11, ms_median = 10.5 }, dh3 = { sr = 0.4, n = 30, ms_median = 11 } },
  analytic = { wsg50 = { sr = 1.0, n = 30, ms_median = 2400 }, dh3 = { sr = 0.97, n = 30, ms_median = 2600 } },
})
out = H.expect_run(0, "2 methods, 2 grippers", viz("results", "--results", W .. "/results.json", "--out", W .. "/fig"))
w = size(W .. "/fig/success_vs_time.png")
C.eq(w, 640, "Fig. 7 width")
H.expect(xg.fs.exists(W .. "/fig/success_by_gripper.png"), "bar chart written")
xg.json.write(W .. "/empty.json", { notes = "nothing" })
H.expect_run(2, "holds no results", viz("results", "--results", W .. "/empty.json", "--out", W .. "/fig2"))

-- Output paths: not a PNG, and a folder that cannot be created.
H.expect_run(2, "must name a .png", viz("heatmap", scene[1], scene[2], "--gripper", "wsg50", "--out", W .. "/h.jpg"))
local _, o2, e2 = H.run(viz("heatmap", scene[1], scene[2], "--gripper", "wsg50", "--out", "/proc/xgrasp/h.png"))
C.contains(o2 .. e2, "/proc/xgrasp/h.png", "an unwritable path is named")
H.expect(not xg.fs.exists(W .. "/h.jpg"), "nothing written for a bad --out")
print("viz cli test passed")
