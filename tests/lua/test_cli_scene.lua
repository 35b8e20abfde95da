-- xgrasp scene and the real-input bindings: RGB-D files and point clouds through PCL agree with
-- the synthetic ground truth; bad inputs are clear errors.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local W = H.work

-- A small dataset gives a scene with its camera files.
H.expect_run(0, "to make", "dataset", "--out", W .. "/ds", "--scenes", "1", "--grippers", "2f-v1", "--seed", "9")
local d = W .. "/ds/scenes/scene-000000"
local truth = xg.scene.load(d)
H.expect(#truth:objects() >= 1)

-- RGB-D files with the camera pose: objects above the table where the ground truth has them
-- (a smoke check; tests/core/scene/test_two_views.cpp holds the strict comparison). Pixels whose
-- true height is within 3 mm of the 5 mm threshold are left out: depth cannot decide them.
local out = H.expect_run(0, "source rgbd", "scene", "--out", W .. "/rgbd", "--rgb", d .. "/camera-rgb.png",
  "--depth", d .. "/camera-depth.tiff", "--camera", d .. "/camera.json")
local n_segments = tonumber(out:match("segments%s+(%d+)"))
H.expect(n_segments and n_segments >= #truth:objects(), out)
local re = xg.scene.load(W .. "/rgbd")
local mask = truth:mask()
local inter, union = 0, 0
for v = 0, re:height() - 1, 2 do
  for u = 0, re:width() - 1, 2 do
    local h, t = re:height_mm(u, v), truth:height_mm(u, v)
    if h and (t < 2 or t > 8) then
      local a = h > 5
      local b = mask:get(u, v) > 0
      if a and b then inter = inter + 1 end
      if a or b then union = union + 1 end
    end
  end
end
H.expect(inter / union >= 0.75, ("RGB-D reprojection IoU %.3f"):format(inter / union))

-- The same frame as a point cloud: PCD round trip, then plane fit and reprojection.
local cloud = xg.cloud.from_rgbd({ rgb = d .. "/camera-rgb.png", depth = d .. "/camera-depth.tiff", camera = d .. "/camera.json" })
H.expect(cloud:organised() and cloud:finite() > 0.8 * cloud:size())
cloud:save(W .. "/frame.pcd")
cloud:save(W .. "/frame.ply", { binary = false })
local back = xg.cloud.load(W .. "/frame.pcd")
H.expect(back:size() == cloud:size() and back:finite() == cloud:finite(), "PCD round trip")
H.expect(xg.cloud.load(W .. "/frame.ply"):finite() == cloud:finite(), "PLY round trip")
local plane = back:fit_plane()
H.expect(plane.inliers > 0.5 * back:finite(), "the table is the dominant plane")
H.expect_run(0, "source cloud", "scene", "--out", W .. "/cloud", "--cloud", W .. "/frame.pcd")
H.expect_run(0, "source synthetic", "scene", "--out", W .. "/syn", "--synthetic", "--seed", "2")
H.expect(xg.image.load(W .. "/syn/preview.png"):width() == 3 * 224)

-- Bad inputs: named files, non-zero exits, no scene folder left behind.
H.write(W .. "/zero.json", '{"fx": 0, "fy": 300, "cx": 160, "cy": 120, "width": 320, "height": 240}')
H.expect_run(1, "zero.json", "scene", "--out", W .. "/bad1", "--depth", d .. "/camera-depth.tiff", "--camera", W .. "/zero.json")
H.write(W .. "/garbage.pcd", "this is not a point cloud\n")
H.expect_run(1, "garbage.pcd", "scene", "--out", W .. "/bad2", "--cloud", W .. "/garbage.pcd")
H.write(W .. "/broken.png", "\137PNG\r\n\26\n truncated")
H.expect_run(1, "broken.png", "scene", "--out", W .. "/bad3", "--depth", W .. "/broken.png", "--camera", d .. "/camera.json")
H.expect_run(2, "exactly one input", "scene", "--out", W .. "/bad4")
H.expect_run(2, "--depth and --camera go together", "scene", "--out", W .. "/bad5", "--depth", d .. "/camera-depth.tiff")
for k = 1, 5 do H.expect(not xg.fs.exists(W .. "/bad" .. k), "bad" .. k .. " was written") end
print("test_cli_scene: ok")

-- Given grasp points (as a source like Jacquard provides them) are labelled as they are; points
-- outside the image are dropped.
local rule = xg.label.rule(xg.gripper.load("2f-v1"):atlas())
local sampled = rule:label(truth)
local given = rule:label(truth, { points = { { 10, 10 }, { 500, 500 } } })
H.expect(given.points == 1 and given.feasible[1] == 0, "a point on the bare table has no feasible action")
H.expect(sampled.points > 100 and sampled.feasible_points > 0, "sampled points around the objects")
print("test_cli_scene (points): ok")
