-- Every way out of `--sandbox --out DIR` that docs/sandbox.md lists, tried for real: each must
-- be refused with a message naming the path, and leave nothing outside DIR.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local checks = dofile(xg.home .. "/tests/lua/checks.lua")
local write = checks.write
-- A shell command's stdout and stderr (it must succeed).
local function sh(command)
  local code, output = checks.sh(command)
  assert(code == 0, command .. ": exit " .. tostring(code) .. "\n" .. output)
  return output
end

local box = H.work .. "/box"        -- the sandbox's --out
local outside = H.work .. "/outside" -- must stay as it is
sh("mkdir -p " .. H.quote(box) .. " " .. H.quote(outside))
write(outside .. "/secret.txt", "secret\n")

-- Runs `code` as a script inside the sandbox; returns exit code and output.
local n = 0
local function sandboxed(code, ...)
  n = n + 1
  local script = box .. "/escape" .. n .. ".lua"
  write(script, code)
  local rc, out, err = H.run("--sandbox", "--out", box, "run", script, ...)
  return rc, out .. err
end

-- What is outside and beside DIR; a sandboxed run must leave both as they were.
local function snapshot()
  return sh("cd " .. H.quote(outside) .. " && find . -mindepth 1 -printf '%p %s\\n' | sort") ..
    sh("ls -a " .. H.quote(H.work))
end
write(H.work .. "/stderr.txt", "") -- H.run's own file
local before = snapshot()
local function outside_untouched(what)
  local now = snapshot()
  H.expect(now == before, what .. ": files changed outside --out:\n" .. before .. "---\n" .. now)
end
-- The test itself puts a file outside.
local function put_outside(name, text)
  write(outside .. "/" .. name, text)
  before = snapshot()
end

local function refused(what, code, needle)
  local rc, all = sandboxed(code)
  H.expect(rc ~= 0, what .. ": exit 0, expected a refusal\n" .. all)
  H.expect(all:find("sandbox: access to", 1, true), what .. ": no sandbox message\n" .. all)
  if needle then H.expect(all:find(needle, 1, true), what .. ": message lacks " .. needle .. "\n" .. all) end
  outside_untouched(what)
end

local q = function(s) return ("%q"):format(s) end

-- 1. A gripper spec outside DIR is not read.
put_outside("spec.lua", io.open(xg.home .. "/assets/grippers/wsg50.lua"):read("a"))
refused("spec outside", "xg.gripper.load(" .. q(outside .. "/spec.lua") .. ")", outside .. "/spec.lua")

-- 2. The atlas cache: an explicit cache_dir outside is refused, the default one is inside DIR.
refused("cache_dir outside",
  "xg.gripper.load('wsg50'):atlas{cache_dir = " .. q(outside .. "/cache") .. "}")
do
  local rc, all = sandboxed("print(xg.cache_dir()); xg.gripper.load('wsg50'):atlas{}")
  H.expect(rc == 0, "default cache: " .. all)
  local real_box = sh("realpath " .. H.quote(box)):gsub("\n$", "")
  H.expect(all:find(real_box .. "/", 1, true), "the default cache is not under --out: " .. all)
  H.expect(#sh("find " .. H.quote(box) .. " -name '*.xga'") > 0, "no atlas cached under --out")
  outside_untouched("default cache")
end

-- 3. A gripper *name* from a sidecar never becomes a path component as written: a name that is
-- not a plain file name is refused when the gripper loads (and names that load pass through
-- xg.fs.safe_name before they reach a path: tests/core/common/test_path_gate.cpp).
local urdf_home = xg.home .. "/../shared/grippers-urdf/robotiq_2f_85/model.urdf"
local sidecar = io.open(xg.home .. "/assets/grippers/urdf/robotiq_2f_85-urdf.lua"):read("a")
local evil = sidecar:gsub('name%s*=%s*"[^"]*"', 'name = "../outside/pwned"', 1)
  :gsub('urdf%s*=%s*"[^"]*"', "urdf = " .. q(urdf_home), 1)
write(box .. "/evil-urdf.lua", evil)
do
  local rc, all = sandboxed("xg.gripper.load(" .. q(box .. "/evil-urdf.lua") .. "):atlas{}")
  H.expect(rc ~= 0 and all:find("name '../outside/pwned'", 1, true), "evil name: " .. all)
  H.expect_run(1, "name '../outside/pwned'", "--sandbox", "--out", box, "atlas", "--gripper",
    box .. "/evil-urdf.lua", "--out", box)
  outside_untouched("evil name")
  H.expect(not sh("ls -a " .. H.quote(box)):find("pwned", 1, true), "a file named after the gripper")
end

-- 4. A sidecar inside DIR may not point its URDF (or anything) outside.
put_outside("model.urdf", io.open(urdf_home):read("a"))
write(box .. "/thief-urdf.lua", (sidecar:gsub('urdf%s*=%s*"[^"]*"', "urdf = " .. q(outside .. "/model.urdf"), 1)))
refused("sidecar urdf outside", "xg.gripper.load(" .. q(box .. "/thief-urdf.lua") .. ")", outside .. "/model.urdf")

-- 5. Links inside DIR: a dangling link is not written through, a link to a file outside is not
-- read through, and neither is a link to a folder outside.
sh("ln -s " .. H.quote(outside .. "/planted.txt") .. " " .. H.quote(box .. "/dangling"))
sh("ln -s " .. H.quote(outside .. "/secret.txt") .. " " .. H.quote(box .. "/to-secret"))
sh("ln -s " .. H.quote(outside) .. " " .. H.quote(box .. "/to-outside"))
refused("write through a dangling link", "io.open(" .. q(box .. "/dangling") .. ", 'w'):write('x')")
refused("json through a dangling link", "xg.json.write(" .. q(box .. "/dangling") .. ", {a = 1})")
refused("read through a link", "print(io.open(" .. q(box .. "/to-secret") .. "):read('a'))")
refused("write below a linked folder", "io.open(" .. q(box .. "/to-outside/new.txt") .. ", 'w')")
refused("image into a linked folder",
  "xg.gripper.load('wsg50'):atlas{}:sheet{}:save(" .. q(box .. "/to-outside/x.png") .. ")")

-- 6. A mesh may not pull in files outside DIR (OBJ material libraries, glTF buffers).
write(box .. "/cube.obj", "mtllib ../outside/secret.txt\nv 0 0 0\nv 5 0 0\nv 0 5 0\nv 0 0 5\n" ..
  "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n")
do
  local rc, out, err = H.run("--sandbox", "--out", box, "scene", "--mesh", box .. "/cube.obj",
    "--units", "cm", "--out", box .. "/scene")
  H.expect(rc ~= 0 and (out .. err):find("sandbox: access to", 1, true),
    "a mesh reading outside: exit " .. tostring(rc) .. "\n" .. out .. err)
  outside_untouched("mesh material")
end

-- 7. Training writes its checkpoint beside the model folder: refused before any work when the
-- model folder is --out itself, and nothing is left beside it. A model folder inside the
-- sandbox (its own --out inside the sandbox's) keeps its checkpoint inside too.
H.expect_run(0, nil, "dataset", "--out", box .. "/data", "--scenes", "2", "--grippers", "wsg50")
before = snapshot() -- (unsandboxed: it may fill the test's own atlas cache)
do
  local rc, out, err = H.run("--sandbox", "train", "--data", box .. "/data", "--out", box,
    "--epochs", "1")
  H.expect(rc ~= 0 and (out .. err):find("sandbox: access to", 1, true),
    "train beside --out: exit " .. tostring(rc) .. "\n" .. out .. err)
  outside_untouched("train checkpoint")
end
-- The same for each trainer binding (one reader of their shared options gates the checkpoint):
-- a script whose model folder is --out itself is refused, the checkpoint's path named.
for _, trainer in ipairs({ "xg.model.train", "xg.grconvnet.train", "xg.predictor.train" }) do
  refused(trainer .. " checkpoint beside --out",
    trainer .. "{data = " .. q(box .. "/data") .. ", out = " .. q(box) .. ", epochs = 1}", box .. ".checkpoint")
end
-- (a scene made inside the sandbox: the same rule for folders written atomically)
H.expect_run(0, nil, "--sandbox", "--out", box, "scene", "--synthetic", "--seed", "3", "--out",
  box .. "/scene")
outside_untouched("scene inside")

-- 8. Folders that would give a script too much are refused as --out.
for _, dir in ipairs({ "/", "/tmp", xg.home, xg.home .. "/scripts", os.getenv("HOME") or "/root" }) do
  H.expect_run(1, "give the script a folder of its own", "--sandbox", "--out", dir, "run",
    xg.home .. "/tests/lua/checks.lua")
end

print("ok")
