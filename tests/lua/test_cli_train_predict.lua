-- xgrasp train and predict end to end on a tiny dataset: losses and curves, resume after kill -9,
-- grasp.json and overlay.png, the camera-frame pose, and bad input.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

H.expect_run(0, "done", "dataset", "--out", W .. "/data", "--scenes", "6", "--grippers", "2f-v1",
  "--seed", "3", "--no-camera", "--stride-px", "6")
local train = { "train", "--data", W .. "/data", "--points-per-scene", "4", "--val-fraction", "0.3",
  "--threads", "1", "--seed", "2" }
local function train_args(out, epochs, ...)
  local a = { table.unpack(train) }
  for _, x in ipairs({ "--out", out, "--epochs", tostring(epochs), ... }) do a[#a + 1] = x end
  return table.unpack(a)
end

local function csv_rows(path)
  local rows = {}
  for line in io.lines(path) do rows[#rows + 1] = line end
  return rows
end

-- Two epochs: losses.csv (header + 2 rows), losses.png, a prototype and the training gripper.
local out = H.expect_run(0, "epoch   2", train_args(W .. "/m", 2, "--notes", "tiny"))
C.contains(out, "losses.png", "train prints where the curves are")
C.contains(out, "awp val hit", "each epoch reports how often the AWP's nearest action passes on validation")
C.eq(#csv_rows(W .. "/m/losses.csv"), 3, "losses.csv rows")
H.expect(xg.image.load(W .. "/m/losses.png"):width() == 640, "losses.png")
local meta = xg.json.read(W .. "/m/model.json")
C.eq(meta.training_grippers[1], "2f-v1", "training gripper recorded")
C.eq(#meta.prototype, 128, "prototype stored")
C.eq(meta.notes, "tiny", "notes stored")

-- Resume after kill -9: start 3 epochs, kill once the first checkpoint exists, resume; the
-- epochs done before the kill are kept exactly.
local parts = { H.quote(H.xgrasp) }
for _, a in ipairs({ train_args(W .. "/k", 3) }) do parts[#parts + 1] = H.quote(a) end
os.execute("(" .. table.concat(parts, " ") .. " > /dev/null 2>&1 & echo $! > " .. H.quote(W .. "/pid") .. ")")
local pid = io.open(W .. "/pid"):read("l")
local before
for _ = 1, 1200 do  -- at most ~60 s
  os.execute("sleep 0.05")
  local f = io.open(W .. "/k.checkpoint/losses.csv")
  if f then
    f:close()
    before = csv_rows(W .. "/k.checkpoint/losses.csv")
    break
  end
end
os.execute("kill -9 " .. pid .. " 2>/dev/null")
H.expect(before and #before >= 2, "no checkpoint appeared before the kill")
H.expect_run(0, "epoch   3", train_args(W .. "/k", 3, "--resume"))
local after = csv_rows(W .. "/k/losses.csv")
C.eq(#after, 4, "resumed run has all three epochs")
for k = 2, #before do C.eq(after[k], before[k], "epoch kept across the kill") end

-- Predict on a scene with a camera: grasp.json fields, the overlay, the camera-frame pose.
H.expect_run(0, "scene", "scene", "--synthetic", "--seed", "5", "--out", W .. "/scene")
out = H.expect_run(0, "grasp.json", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--top-k", "4", "--out", W .. "/p")
local g = xg.json.read(W .. "/p/grasp.json")
C.eq(g.gripper, "wsg50", "grasp.gripper")
for _, k in ipairs({ "angle_deg", "width_index", "width_mm", "score" }) do
  H.expect(type(g[k]) == "number", "grasp." .. k .. " missing")
end
C.eq(#g.point_px, 2, "point_px")
C.eq(#g.candidates, 4, "top-k candidates")
C.eq(g.candidates[1].angle_index, g.angle_index, "the grasp is the first candidate")
H.expect(g.timing_ms.total >= g.timing_ms.gripper and g.timing_ms.gripper > 0, "timings")
C.eq(g.method, "awp", "grasp.method")
H.expect(g.feasible == true, "an awp grasp is always proposed")
H.expect(g.width_mm >= 0 and g.width_mm <= 110 + 1e-9, "width within the WSG 50 stroke")
H.expect(math.abs(g.angle_deg - 5 * g.angle_index) < 1e-9, "angle_deg = 5 * angle_index")
-- The default pick is "window": every candidate at the one widened width; "nearest" is the
-- paper's rule, and anything else is refused.
C.eq(g.settings.pick, "window", "grasp.settings.pick")
for _, c in ipairs(g.candidates) do C.eq(c.width_index, g.width_index, "window candidates share the width") end
H.expect_run(0, "grasp.json", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--pick", "nearest", "--out", W .. "/pn")
C.eq(xg.json.read(W .. "/pn/grasp.json").settings.pick, "nearest", "grasp.settings.pick nearest")
H.expect_run(2, "window", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--pick", "best", "--out", W .. "/pb")
-- Points are ranked by the AWP's distance, from the blurred heatmap, by default; "score" and no
-- blur are the rule before (tests/core/model/test_model.cpp checks both orders); with "score"
-- the grasp is the candidate of the highest score.
C.eq(g.settings.rank, "distance", "grasp.settings.rank")
C.eq(g.settings.heat_blur_px, 2, "grasp.settings.heat_blur_px")
H.expect_run(0, "grasp.json", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--rank", "score", "--heat-blur-px", "0", "--points", "3",
  "--top-k", "6", "--out", W .. "/ps")
local gs = xg.json.read(W .. "/ps/grasp.json")
C.eq(gs.settings.rank, "score", "grasp.settings.rank score")
C.eq(gs.settings.heat_blur_px, 0, "grasp.settings.heat_blur_px 0")
for _, c in ipairs(gs.candidates) do H.expect(c.score <= gs.score + 1e-6, "the grasp has the highest score") end
H.expect_run(2, "distance", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--rank", "heat", "--out", W .. "/pr")
H.expect_run(2, "heat-blur-px", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/m", "--heat-blur-px", "40", "--out", W .. "/pr")
-- The camera looks down at the table from 0.45-0.65 m: the grasp is in front of it, the
-- approach points away from the camera, and both directions are unit vectors.
local pc = g.pose_camera
H.expect(pc, "pose_camera missing for a scene with a camera")
H.expect(pc.position_m[3] > 0.3 and pc.position_m[3] < 0.8, "camera depth " .. pc.position_m[3])
H.expect(pc.approach[3] > 0.8, "approach should point into the image")
local n = math.sqrt(pc.closing[1] ^ 2 + pc.closing[2] ^ 2 + pc.closing[3] ^ 2)
H.expect(math.abs(n - 1) < 1e-9, "closing is a unit vector")
-- The quaternion (x, y, z, w) turns the gripper's +z onto the approach and +x onto closing.
local q = pc.orientation_xyzw
C.eq(#q, 4, "orientation_xyzw has 4 entries")
local x, y, z, w = q[1], q[2], q[3], q[4]
H.expect(math.abs(x * x + y * y + z * z + w * w - 1) < 1e-6, "orientation is a unit quaternion")
local zaxis = { 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y) }
local xaxis = { 1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y) }
for k = 1, 3 do
  H.expect(math.abs(zaxis[k] - pc.approach[k]) < 1e-6, "quaternion z is the approach")
  H.expect(math.abs(xaxis[k] - pc.closing[k]) < 1e-6, "quaternion x is the closing direction")
end
local overlay = xg.image.load(W .. "/p/overlay.png")
C.eq(overlay:width(), 2 * 2 * 224, "overlay shows scene and heatmap at 2x")

-- A camera's RGB-D files and a point cloud go through the same reprojection as xgrasp scene.
H.expect_run(0, "to make", "dataset", "--out", W .. "/cam", "--scenes", "1", "--grippers", "2f-v1", "--seed", "9")
local d = W .. "/cam/scenes/scene-000000"
H.expect_run(0, "camera    position", "predict", "--rgb", d .. "/camera-rgb.png", "--depth",
  d .. "/camera-depth.tiff", "--intrinsics", d .. "/camera.json", "--gripper", "robotiq_3f",
  "--method", "awp", "--model", W .. "/m", "--out", W .. "/prgbd")
H.expect(xg.json.read(W .. "/prgbd/grasp.json").pose_camera, "RGB-D input gives pose_camera")
xg.cloud.from_rgbd({ rgb = d .. "/camera-rgb.png", depth = d .. "/camera-depth.tiff",
  camera = d .. "/camera.json" }):save(W .. "/frame.pcd")
H.expect_run(0, "grasp.json", "predict", "--cloud", W .. "/frame.pcd", "--gripper", "delto_dg4f",
  "--method", "awp", "--model", W .. "/m", "--out", W .. "/pcloud")
C.eq(xg.json.read(W .. "/pcloud/grasp.json").fingers, 4, "cloud input, 4 fingers")
H.expect_run(2, "--depth and --intrinsics go together", "predict", "--depth", d .. "/camera-depth.tiff",
  "--gripper", "wsg50", "--out", W .. "/x")

-- Bad input: exit codes and messages that name the problem; nothing half-written.
H.expect_run(2, "give exactly one input", "predict", "--gripper", "wsg50", "--out", W .. "/x")
H.expect_run(1, "cannot read", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/nope", "--out", W .. "/x")
os.execute("cp -r " .. H.quote(W .. "/m") .. " " .. H.quote(W .. "/cut") .. " && truncate -s 2000 " .. H.quote(W .. "/cut/weights.pt"))
H.expect_run(1, "truncated or corrupt", "predict", "--scene", W .. "/scene", "--gripper", "wsg50",
  "--method", "awp", "--model", W .. "/cut", "--out", W .. "/x")
H.expect(not xg.fs.exists(W .. "/x/grasp.json"), "a failed predict wrote grasp.json")
H.expect_run(1, "unknown gripper", "predict", "--scene", W .. "/scene", "--gripper", "no-such",
  "--method", "awp", "--model", W .. "/m", "--out", W .. "/x")
H.expect_run(1, "dataset.json", "train", "--data", W .. "/scene", "--out", W .. "/bad")

-- The ablation options: recorded in the model; a value outside the choices is a usage error.
H.expect_run(0, "epoch   1", train_args(W .. "/abl", 1, "--labels", "base", "--gripper-channels", "path",
  "--awp-loss", "contrastive", "--train-grippers", "2f-v1"))
local abl = xg.model.load(W .. "/abl"):meta()
C.eq(abl.gripper_channels, "path", "gripper channels recorded")
C.contains(abl.notes, "labels base", "label kind in the notes")
C.contains(abl.notes, "AWP loss contrastive", "loss in the notes")
H.expect_run(2, "--awp-loss must be one of triplet, triplet-all, contrastive, regression, listwise, got 'hinge'",
  train_args(W .. "/bad", 1, "--awp-loss", "hinge"))
-- The aligned AWP: its own loss by default, recorded as its fusion; listwise is its alone.
H.expect_run(0, "epoch   1", train_args(W .. "/aligned", 1, "--awp-fusion", "aligned"))
local al = xg.model.load(W .. "/aligned"):meta()
C.eq(al.awp_fusion, "aligned", "fusion recorded")
C.contains(al.notes, "AWP loss listwise", "the aligned AWP's default loss")
H.expect_run(1, "listwise trains the aligned AWP", train_args(W .. "/bad", 1, "--awp-loss", "listwise"))
H.expect_run(1, "has no labels for gripper 'wsg50'", train_args(W .. "/bad", 1, "--train-grippers", "wsg50"))
H.expect_run(2, "options of --arch xgrasp", train_args(W .. "/bad", 1, "--arch", "grconvnet", "--labels", "base"))
-- Camera views need a dataset that has them; this one was made with --no-camera.
H.expect_run(1, "--no-camera", train_args(W .. "/bad", 1, "--camera-views", "0.5"))
H.expect(not xg.fs.exists(W .. "/bad/model.json"), "a refused training wrote a model")
print("ok")
