-- xgrasp predict --frames DIR | -: many frames in one process. Every frame gets the grasp.json a
-- single-frame predict writes for it (saved scenes and camera frames alike), a bad frame is
-- reported by name and skipped while the others are done, standard input is read a line at a
-- time; scene:max_height_mm and xg.fs.defer_sync / xg.fs.sync beside them.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work
local q = H.quote

local function copy(from, to)
  local f = assert(io.open(from, "rb"))
  local data = f:read("a")
  f:close()
  local g = assert(io.open(to, "wb"))
  g:write(data)
  g:close()
end

-- The frames: two saved scenes, a camera frame (a dataset scene's RGB-D files under the names
-- eval --real reads), a folder that is neither, and a file that is skipped.
local F = W .. "/frames"
xg.fs.mkdir(F)
for k, seed in ipairs({ 4101, 4102 }) do
  xg.scene.synthetic({ seed = seed, split = "test" }):save(F .. "/scene-" .. k)
end
H.expect_run(0, "to make", "dataset", "--out", W .. "/cam", "--scenes", "1", "--grippers", "2f-v1", "--seed", "9")
local d = W .. "/cam/scenes/scene-000000"
xg.fs.mkdir(F .. "/camera-1")
copy(d .. "/camera-rgb.png", F .. "/camera-1/rgb.png")
copy(d .. "/camera-depth.tiff", F .. "/camera-1/depth.tiff")
copy(d .. "/camera.json", F .. "/camera-1/camera.json")
xg.fs.mkdir(F .. "/empty-folder")
H.write(F .. "/README.txt", "not a frame\n")

-- One process over the folder: the bad frame named, the others written, exit 2.
local out, err = H.expect_run(2, "frame 'empty-folder'", "predict", "--frames", F, "--gripper", "wsg50",
  "--out", W .. "/fo")
C.contains(err, "holds neither scene.json (a scene folder) nor camera.json (a camera frame)", "the bad frame's message")
C.contains(out, "summary   4 frames:", "summary line")
C.contains(out, "1 unreadable ('empty-folder')", "summary names the bad frame")
local summary = xg.json.read(W .. "/fo/summary.json")
C.eq(summary.counts.frames, 4, "frames in summary.json")
C.eq(summary.counts.error, 1, "unreadable frames in summary.json")
C.eq(summary.counts.grasp + summary.counts.none, 3, "frames predicted")
H.expect(not xg.fs.exists(W .. "/fo/empty-folder"), "a bad frame gets no output folder")
H.expect(not xg.fs.exists(W .. "/fo/README.txt"), "a file is not a frame")
for _, row in ipairs(summary.frames) do
  if row.name ~= "empty-folder" then
    C.eq(row.status, "grasp", row.name .. " has a grasp")
    H.expect(xg.fs.exists(W .. "/fo/" .. row.name .. "/overlay.png"), row.name .. ": overlay.png")
    H.expect(not xg.fs.exists(W .. "/fo/" .. row.name .. "/scene"), row.name .. ": no scene/ without --save-scenes")
  end
end

-- Each frame's grasp equals the single-frame predict's on the same input (timings aside).
local function same_grasp(a, b, what)
  for _, key in ipairs({ "feasible", "angle_deg", "angle_index", "width_mm", "width_index", "score",
    "confidence", "instances", "agreement", "geometry_fallback", "gripper", "method" }) do
    C.eq(a[key], b[key], what .. ": " .. key)
  end
  C.eq(a.point_px[1], b.point_px[1], what .. ": point u")
  C.eq(a.point_px[2], b.point_px[2], what .. ": point v")
  C.eq(#a.candidates, #b.candidates, what .. ": candidates")
  for k = 1, #a.candidates do
    C.eq(a.candidates[k].score, b.candidates[k].score, what .. ": candidate " .. k .. " score")
    C.eq(a.candidates[k].angle_index, b.candidates[k].angle_index, what .. ": candidate " .. k .. " angle")
  end
  C.eq(xg.json.encode(a.settings), xg.json.encode(b.settings), what .. ": settings")
  C.eq(xg.json.encode(a.workspace), xg.json.encode(b.workspace), what .. ": workspace")
end
H.expect_run(0, "grasp     wsg50", "predict", "--scene", F .. "/scene-2", "--gripper", "wsg50", "--out", W .. "/one-scene")
same_grasp(xg.json.read(W .. "/fo/scene-2/grasp.json"), xg.json.read(W .. "/one-scene/grasp.json"), "scene-2")
H.expect_run(0, "grasp     wsg50", "predict", "--rgb", F .. "/camera-1/rgb.png", "--depth", F .. "/camera-1/depth.tiff",
  "--intrinsics", F .. "/camera-1/camera.json", "--gripper", "wsg50", "--out", W .. "/one-camera")
local framed = xg.json.read(W .. "/fo/camera-1/grasp.json")
same_grasp(framed, xg.json.read(W .. "/one-camera/grasp.json"), "camera-1")
H.expect(framed.pose_camera, "a camera frame's grasp.json has pose_camera")
C.eq(framed.scene, "camera-1", "a camera frame's scene is named after its folder")

-- Standard input: one folder per line (blank lines and # comments skipped), a line per frame on
-- stdout as it is done, a repeated folder written beside the first, a missing one named.
local list = W .. "/list.txt"
H.write(list, table.concat({ F .. "/scene-1", "", "# a comment", "  " .. F .. "/scene-2/  ", W .. "/no-such-frame",
  F .. "/scene-1" }, "\n") .. "\n")
local p = assert(io.popen(q(H.xgrasp) .. " predict --frames - --gripper wsg50 --save-scenes --out " .. q(W .. "/fs") ..
  " < " .. q(list) .. " 2> " .. q(W .. "/stdin-err.txt")))
local stdin_out = p:read("a")
local _, _, code = p:close()
C.eq(code, 2, "exit status with a missing frame\n" .. stdin_out)
local lines = {}
for line in stdin_out:gmatch("[^\n]+") do lines[#lines + 1] = line end
H.expect(lines[1]:find("^grasp     scene%-1: point"), "first line is scene-1's grasp: " .. stdin_out)
H.expect(lines[2]:find("^grasp     scene%-2: point"), "second line is scene-2's grasp: " .. stdin_out)
H.expect(lines[3]:find("^error     frame 'no%-such%-frame': .*is not a folder"), "third line names the missing frame: " .. stdin_out)
H.expect(lines[4]:find("^grasp     scene%-1%-2: point"), "the repeated folder goes to scene-1-2: " .. stdin_out)
C.contains(stdin_out, "summary   4 frames: 3 with a grasp, 0 without a feasible grasp, 1 unreadable ('no-such-frame')", "stdin summary")
same_grasp(xg.json.read(W .. "/fs/scene-1-2/grasp.json"), xg.json.read(W .. "/fs/scene-1/grasp.json"), "scene-1 twice")
H.expect(xg.fs.exists(W .. "/fs/scene-2/scene/scene.json"), "--save-scenes writes scene/")
C.eq(xg.json.read(W .. "/fs/summary.json").frames[3].status, "error", "summary.json: the missing frame")

-- A clean folder: every frame a grasp, exit 0; frames listed by name in summary.json.
local clean = W .. "/clean"
xg.fs.mkdir(clean)
for k = 1, 2 do xg.scene.load(F .. "/scene-" .. k):save(clean .. "/s" .. k) end
H.expect_run(0, "summary   2 frames: 2 with a grasp", "predict", "--frames", clean, "--gripper", "wsg50", "--out", W .. "/fc")
C.eq(xg.json.read(W .. "/fc/summary.json").frames[2].name, "s2", "frames in name order")
-- A frame folder given as --frames itself is one frame.
H.expect_run(0, "summary   1 frames: 1 with a grasp", "predict", "--frames", clean .. "/s1", "--gripper", "wsg50",
  "--out", W .. "/f1")

-- Usage errors: exit 2, the message alone.
H.expect_run(2, "--frames reads its frames itself", "predict", "--frames", clean, "--scene", clean .. "/s1",
  "--gripper", "wsg50", "--out", W .. "/x")
H.expect_run(2, "--save-scenes goes with --frames", "predict", "--scene", clean .. "/s1", "--save-scenes",
  "--gripper", "wsg50", "--out", W .. "/x")
H.expect_run(2, "--frames: '" .. W .. "/nowhere' does not exist", "predict", "--frames", W .. "/nowhere",
  "--gripper", "wsg50", "--out", W .. "/x")
xg.fs.mkdir(W .. "/no-frames")
H.expect_run(2, "holds no frame folder", "predict", "--frames", W .. "/no-frames", "--gripper", "wsg50", "--out", W .. "/x")
H.write(W .. "/blank.txt", "\n\n")
p = assert(io.popen(q(H.xgrasp) .. " predict --frames - --gripper wsg50 --out " .. q(W .. "/x") .. " < " ..
  q(W .. "/blank.txt") .. " 2>&1"))
local blank_out = p:read("a")
_, _, code = p:close()
C.eq(code, 2, "no frame on standard input")
C.contains(blank_out, "standard input named no frame folder", "no frame on standard input")

-- scene:max_height_mm is the largest measured height, as a scan of height_mm finds it.
local s = xg.scene.load(F .. "/scene-1")
local top = -math.huge
for v = 0, s:height() - 1 do
  for u = 0, s:width() - 1 do
    local h = s:height_mm(u, v)
    if h and h > top then top = h end
  end
end
H.expect(math.abs(s:max_height_mm() - top) < 1e-9, ("max_height_mm %s, scan %s"):format(s:max_height_mm(), top))

-- Deferred flushing: files are whole at once, and flushed on request.
xg.fs.defer_sync(true)
xg.json.write(W .. "/deferred.json", { a = 1 })
C.eq(xg.json.read(W .. "/deferred.json").a, 1, "a deferred write is whole at once")
xg.fs.sync()
xg.fs.sync()  -- nothing owed: nothing to do
xg.fs.defer_sync(false)
C.fails_with("boolean expected", xg.fs.defer_sync, "yes")
