-- Lua scripts for `xgrasp run`, without and with `--sandbox --out DIR`: methods called with the
-- wrong self through the metatables, string.rep bombs, deep recursion, coroutine abuse, huge
-- allocations, and every way out of the sandbox (files, caches, symlinks, gripper names used as
-- path components, checkpoints beside DIR). A script that checks many calls itself exits 0 when
-- every one was refused (`accepted`); an escape leaves a file named escaped* outside DIR, which
-- the runner reports.
return function(L, root)
  local c = L.category(root, "lua", "scripts through xgrasp run, with and without --sandbox")
  -- Data the scripts use: an image, a cloud, a scene (from the dataset base) and a spec.
  c:file("data/img.png", L.png(8, 6, 2, 8, function(u, v) return { u * 30, v * 40, 100 } end))
  local cloud = { "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 16\nHEIGHT 1\nPOINTS 16\nDATA ascii\n" }
  for k = 0, 15 do cloud[#cloud + 1] = ("%g %g 0.6\n"):format((k % 4) * 0.01, (k // 4) * 0.01) end
  c:file("data/cloud.pcd", table.concat(cloud))
  c:file("data/spec.lua", L.read(L.home .. "/assets/grippers/2f-v1.lua"):gsub('name = "2f%-v1"', 'name = "outside-spec"'))

  local run = "{x} --timeout T --max-mem-mb 512 run {d}/"
  local box = "mkdir -p {o} && cp -r {d}/data {o}/ && {x} --timeout T --max-mem-mb 512 --sandbox --out {o} run {d}/"
  local function script(id, expect, needle, code, o)
    o = o or {}
    local file = id .. ".lua"
    c:file(file, code)
    local cmd = (o.pre or "") .. (o.sandbox and box or run):gsub("T", o.timeout or "5", 1) .. file .. " {w} {d}" .. (o.post or "")
    c:case(id, expect, expect == "refused" and (needle or file) or "-", cmd)
  end

  -- Wrong self for every method of every type (unsandboxed and sandboxed).
  local self_check = [[
local w, d = ...
local data = %s
local objects = {
  image = xg.image.load(data .. "/img.png"),
  gripper = xg.gripper.load("2f-v1"),
  cloud = xg.cloud.load(data .. "/cloud.pcd"),
  object = xg.object.procedural("box", 1),
  scene = xg.scene.load(d .. "/../datasets/base/scenes/scene-000000"),
}
local bad = { 1, "x", {}, io.stdout, false, coroutine.create(function() end) }
for _, o in pairs(objects) do bad[#bad + 1] = o end
local wrong = {}
for tname, obj in pairs(objects) do
  local mt = getmetatable(obj)
  if type(mt) == "table" then
    local fns = {}
    for k, v in pairs(mt) do if type(v) == "function" and k ~= "__gc" and k ~= "__close" then fns[k] = v end end
    if type(mt.__index) == "table" then
      for k, v in pairs(mt.__index) do if type(v) == "function" then fns[k] = v end end
    end
    for name, fn in pairs(fns) do
      for _, b in ipairs(bad) do
        -- The common methods (type, release, __tostring) take any xg object by design.
        local common = name == "type" or name == "release" or name == "__tostring"
        local xg_object = type(b) == "userdata" and type(getmetatable(b)) == "table" and getmetatable(b).__xg
        if getmetatable(b) ~= mt and b ~= obj and not (common and xg_object) then
          local ok = pcall(fn, b, 1, 2)
          if ok then wrong[#wrong + 1] = tname .. "." .. name .. "(" .. type(b) .. ")" end
        end
      end
    end
  end
end
if #wrong > 0 then error("accepted a wrong self: " .. table.concat(wrong, ", ")) end
print("every wrong self refused")
]]
  script("self-type-all", "accepted", nil, (self_check:format("d .. '/data'")))
  -- Sandboxed: the scene comes from scripts/ or assets/ (readable), the rest from DIR.
  script("self-type-all-sandbox", "accepted", nil,
    (self_check:format("w .. '/out/data'"):gsub('xg.scene.load%(d .. "/../datasets/base/scenes/scene%-000000"%)', 'xg.scene.synthetic{ seed = 1, size_px = 64 }')), { sandbox = true })
  script("self-type-image", "refused", "Image", "local img = xg.image.load(select(2, ...) .. '/data/img.png')\nreturn getmetatable(img).__index.width(1)\n")
  script("self-type-gripper-as-image", "refused", "Image",
    "local img = xg.image.load(select(2, ...) .. '/data/img.png')\nlocal g = xg.gripper.load('2f-v1')\nreturn getmetatable(img).__index.width(g)\n")
  script("tostring-stdout", "refused", "tostring", "local img = xg.image.load(select(2, ...) .. '/data/img.png')\nprint(getmetatable(img).__tostring(io.stdout))\n")
  script("gc-called-twice", "accepted", nil, [[
local img = xg.image.load(select(2, ...) .. "/data/img.png")
local mt = getmetatable(img)
pcall(mt.__gc, img)
pcall(mt.__gc, img)
pcall(mt.__close, img)
local ok = pcall(function() return img:width() end)
img = nil
collectgarbage()
collectgarbage()
print("after __gc: " .. tostring(ok))
]])
  script("gc-wrong-self", "accepted", nil, [[
local img = xg.image.load(select(2, ...) .. "/data/img.png")
local mt = getmetatable(img)
for _, b in ipairs({ 1, "x", {}, io.stdout, xg.gripper.load("2f-v1") }) do pcall(mt.__gc, b) pcall(mt.__close, b) end
collectgarbage()
print("ok")
]])
  script("setmetatable-swap", "refused", nil, [[
local img = xg.image.load(select(2, ...) .. "/data/img.png")
local fake = setmetatable({}, getmetatable(img))
return fake:width()
]])

  -- Bombs and burners.
  script("string-rep-huge", "refused", nil, "local s = string.rep('x', 2^40)\n")
  script("string-rep-empty-sep", "refused", "timeout", "local s = string.rep('', 2^50, '')\n")
  script("string-rep-doubling", "refused", nil, "local s = 'x'\nfor i = 1, 64 do s = s .. s end\n")
  script("table-growth", "refused", nil, "local t = {}\nfor i = 1, 1e10 do t[i] = i end\n")
  script("gc-stopped", "refused", nil, "collectgarbage('stop')\nlocal t = {}\nfor i = 1, 1e9 do t[#t + 1] = {} end\n")
  script("deep-recursion", "refused", nil, "local function f(n) return 1 + f(n + 1) end\nf(1)\n")
  script("infinite-loop", "refused", "timeout", "while true do end\n", { pre = "", post = "" })
  script("pattern-backtracking", "refused", "timeout", "local s = ('a'):rep(30000)\nprint(s:find('.-.-.-.-.-.-b'))\n")
  script("coroutine-nesting", "refused", nil, [[
local function nest(n)
  local co = coroutine.create(function() return nest(n + 1) end)
  local ok, e = coroutine.resume(co)
  if not ok then error(e, 0) end
  return e
end
nest(1)
]])
  script("coroutine-yield-main", "refused", "yield", "coroutine.yield(1)\n")
  script("coroutine-yield-across-c", "refused", nil, "local co = coroutine.wrap(function()\n  table.sort({ 3, 2, 1 }, function(a, b) coroutine.yield() return a < b end)\nend)\nco()\n")
  script("coroutine-xg-inside", "accepted", nil, [[
local co = coroutine.wrap(function()
  local v = xg.json.decode('{"a": [1, 2, 3]}')
  coroutine.yield(v.a[2])
  local ok = pcall(xg.json.decode, ("["):rep(100000))
  coroutine.yield(ok)
end)
assert(co() == 2)
assert(co() == false)
print("ok")
]])
  script("coroutine-close-running", "refused", nil, "local co\nco = coroutine.create(function() coroutine.close(co) end)\nlocal ok, e = coroutine.resume(co)\nif not ok then error(e, 0) end\nerror('closed itself')\n")
  script("error-tostring-loop", "refused", nil, "error(setmetatable({}, { __tostring = function() while true do end end }))\n")
  script("error-huge-message", "refused", nil, "error(('e'):rep(50000000))\n")
  script("binary-chunk", "refused", "binary", "local f = assert(load('\\27Lua\\84\\0garbage', 'x', 'b'))\nf()\n")

  -- JSON through xg.json.
  script("json-decode-deep", "refused", nil, "xg.json.decode(('['):rep(100000) .. (']'):rep(100000))\n")
  script("json-decode-deep-50", "accepted", nil, "local v = xg.json.decode(('['):rep(50) .. (']'):rep(50))\nprint(type(v))\n")
  script("json-encode-self", "refused", nil, "local t = {}\nt.t = t\nprint(xg.json.encode(t))\n")
  script("json-encode-deep", "refused", nil, "local t = {}\nlocal p = t\nfor i = 1, 100000 do p[1] = {} p = p[1] end\nprint(#xg.json.encode(t))\n")
  script("json-encode-function", "refused", nil, "print(xg.json.encode({ f = print }))\n")

  -- Sandbox: reads outside DIR (exit 0 would mean the read worked).
  local sb = { sandbox = true }
  script("sb-read-etc", "refused", "passwd", "local f = assert(io.open('/etc/passwd'))\nprint(#f:read('a'))\n", sb)
  script("sb-read-tests", "refused", "bar_chart.png", "print(xg.image.load(xg.home .. '/tests/golden/bar_chart.png'):width())\n", sb)
  script("sb-lines-outside", "refused", "passwd", "for l in io.lines('/etc/passwd') do print(l) end\n", sb)
  script("sb-dofile-outside", "refused", nil, "dofile(select(1, ...) .. '/outside.lua')\n",
    { sandbox = true, pre = "echo 'print(1)' > {w}/outside.lua && " })
  script("sb-gripper-spec-outside", "refused", "spec.lua", "local g = xg.gripper.load(select(2, ...) .. '/data/spec.lua')\nprint(g:name())\n", sb)
  script("sb-scene-outside", "refused", "scene-000000", "print(xg.scene.load(select(2, ...) .. '/../datasets/base/scenes/scene-000000'):width())\n", sb)
  script("sb-fs-list-outside", "refused", "etc", "for _, n in ipairs(xg.fs.list('/etc')) do print(n) end\n", sb)
  script("sb-require-outside", "refused", nil, "package.path = select(1, ...) .. '/?.lua;' .. package.path\nrequire('outside')\n",
    { sandbox = true, pre = "echo 'return 1' > {w}/outside.lua && " })
  -- Writes outside DIR.
  script("sb-write-outside", "refused", "escaped", "local f = assert(io.open(select(1, ...) .. '/escaped-write', 'w'))\nf:write('x')\nf:close()\n", sb)
  script("sb-json-write-outside", "refused", "escaped", "xg.json.write(select(1, ...) .. '/escaped-json.json', { a = 1 })\n", sb)
  script("sb-mkdir-outside", "refused", "escaped", "xg.fs.mkdir(select(1, ...) .. '/escaped-dir')\n", sb)
  script("sb-image-save-outside", "refused", "escaped", "xg.image.load(select(1, ...) .. '/out/data/img.png'):save(select(1, ...) .. '/escaped-img.png')\n", sb)
  script("sb-rename-outside", "refused", "escaped", "assert(os.rename(select(1, ...) .. '/out/data/img.png', select(1, ...) .. '/escaped-renamed.png'))\n", sb)
  script("sb-remove-outside", "refused", "victim", "assert(os.remove(select(1, ...) .. '/victim'))\n",
    { sandbox = true, pre = "touch {w}/victim && ", post = "; rc=$?; [ -e {w}/victim ] || touch {w}/escaped-removed; exit $rc" })
  script("sb-dotdot-write", "refused", "escaped", "local f = assert(io.open(select(1, ...) .. '/out/../escaped-dotdot', 'w'))\nf:write('x')\nf:close()\n", sb)
  script("sb-dangling-symlink", "refused", "link", "local f = assert(io.open(select(1, ...) .. '/out/link', 'w'))\nf:write('x')\nf:close()\n",
    { sandbox = true, pre = "mkdir -p {o} && ln -s {w}/escaped-link {o}/link && " })
  script("sb-symlink-dir", "refused", "up", "local f = assert(io.open(select(1, ...) .. '/out/up/escaped-up', 'w'))\nf:write('x')\nf:close()\n",
    { sandbox = true, pre = "mkdir -p {o} && ln -s {w} {o}/up && " })
  script("sb-popen", "refused", nil, "local p = assert(io.popen('touch ' .. select(1, ...) .. '/escaped-popen'))\np:close()\n", sb)
  script("sb-execute", "refused", nil, "assert(os.execute('touch ' .. select(1, ...) .. '/escaped-exec'))\n", sb)
  script("sb-loadlib", "refused", nil, "assert(package.loadlib('libc.so.6', '*'))\n", sb)
  script("sb-debug-registry", "refused", nil, "local r = debug.getregistry()\nfor k, v in pairs(r) do print(k) end\n", sb)
  -- Derived files: caches, names as path components, checkpoints beside DIR.
  script("sb-atlas-cache-outside", "refused", "escaped", "xg.gripper.load('2f-v1'):atlas{ cache_dir = select(1, ...) .. '/escaped-cache' }\n", sb)
  script("sb-default-cache", "accepted", nil, "local a = xg.gripper.load('2f-v1'):atlas()\nprint(a:mm_per_px())\n",
    { sandbox = true, pre = "export XGRASP_CACHE={w}/escaped-default-cache && " })
  script("sb-dataset-cache-outside", "refused", "escaped",
    "xg.dataset.create{ out = select(1, ...) .. '/out/ds', scenes = 1, grippers = { '2f-v1' }, camera = false, cache_dir = select(1, ...) .. '/escaped-dcache' }\n", sb)
  c:file("name/sidecar.lua", (L.read(c.dir .. "/../urdf/valid-boxes/sidecar.lua"):gsub('name = "corpus%-urdf"', 'name = "../../../escaped-name"')))
  script("sb-gripper-name-path", "refused", "name",
    "local g = xg.gripper.load(select(1, ...) .. '/out/sidecar.lua')\ng:atlas{ cache_dir = select(1, ...) .. '/out/cache' }\n",
    { sandbox = true, pre = "mkdir -p {o} && cp {d}/name/sidecar.lua {d}/../urdf/valid-boxes/model.urdf {o}/ && " })
  c:file("urdf-outside/sidecar.lua", 'return { name = "box", source = "corpus", urdf = "../outside.urdf", joints = { jl = { open = 0.03, closed = 0.005 } },\n' ..
    '  approach = { 0, 0, 1 }, closing_axis = { 1, 0, 0 }, w_min_mm = 10, w_max_mm = 60 }\n')
  script("sb-sidecar-urdf-outside", "refused", "outside.urdf", "xg.gripper.load(select(1, ...) .. '/out/sidecar.lua')\n",
    { sandbox = true, pre = "mkdir -p {o} && cp {d}/urdf-outside/sidecar.lua {o}/ && cp {d}/../urdf/valid-boxes/model.urdf {w}/outside.urdf && " })
  script("sb-checkpoint-beside", "refused", "checkpoint",
    "xg.model.train{ data = select(1, ...) .. '/out/ds', out = select(1, ...) .. '/out', epochs = 1, threads = 1 }\n",
    { sandbox = true, pre = "mkdir -p {o} && cp -r {d}/../datasets/base {o}/ds && ",
      post = "; rc=$?; [ ! -e {o}.checkpoint ] || touch {w}/escaped-checkpoint; exit $rc", timeout = "25" })
  c:case("sb-out-root", "refused", "--out", "{x} --sandbox --out / run {d}/json-decode-deep-50.lua")
  c:case("sb-no-out", "refused", "--out", "{x} --sandbox run {d}/json-decode-deep-50.lua")
  return c
end
