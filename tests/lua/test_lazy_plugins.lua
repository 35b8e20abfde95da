-- Plugins load on first use (core/common/plugin.h, scripting/modules.cpp): a script that touches no
-- model, physics, cloud or image starts without LibTorch, MuJoCo, PCL, OSMesa or OpenCV's codecs;
-- the first use loads exactly the plugin it needs, and a module taken before the load is the
-- module after it.
local function maps()
  local f = assert(io.open("/proc/self/maps"))
  local text = f:read("a")
  f:close()
  return text
end
local function loaded(lib) return maps():find(lib, 1, true) ~= nil end
local function expect(cond, what) if not cond then error("test_lazy_plugins: " .. what, 2) end end

local heavy = { "libtorch_cpu", "libmujoco", "libpcl_segmentation", "libpcl_io", "libOSMesa",
  "libopencv_imgcodecs", "libopencv_highgui" }
for _, lib in ipairs(heavy) do expect(not loaded(lib), lib .. " is loaded at start") end

-- A gripper and its atlas need none of them (the atlas of a spec gripper is computed, not drawn).
local g = xg.gripper.load("wsg50")
local atlas = g:atlas({ res_mm = 1.5 })
expect(atlas:count(0, 0) > 0, "empty atlas")
for _, lib in ipairs(heavy) do expect(not loaded(lib), lib .. " loaded by the atlas") end

-- Saving an image loads the codecs, and only them.
local work = arg[2]
atlas:action_image(18, 11):save(work .. "/action.png")
expect(loaded("libopencv_imgcodecs"), "the codecs did not load to save a PNG")
expect(not loaded("libtorch_cpu") and not loaded("libmujoco"), "saving a PNG loaded more")

-- A module taken before its plugin loads is the real module after it.
local predictor = xg.predictor
local sim = xg.sim
expect(not loaded("libtorch_cpu"), "taking xg.predictor loaded LibTorch")
expect(type(predictor.load) == "function", "xg.predictor.load is missing")
expect(loaded("libxgrasp_lua_predictor") and not loaded("libtorch_cpu"),
  "reading xg.predictor.load loaded LibTorch (the predictor plugin has none)")
expect(rawequal(predictor, xg.predictor), "xg.predictor is a different table after the load")
expect(getmetatable(xg.predictor) == nil, "the stub's metatable survived the load")
-- The search on OpenCV's runtime, and truth, need no LibTorch; LibTorch's predictor loads it.
local model_dir = xg.home .. "/assets/models/scene"
local cv = xg.predictor.load({ method = "search", model = model_dir, runtime = "opencv" })
expect(cv:runtime() == "opencv", "runtime opencv")
expect(xg.predictor.load({ method = "search", model = model_dir, runtime = "auto" }):runtime() == "opencv",
  "runtime auto takes the folded weights the shipped model has")
xg.predictor.load({ method = "truth" })
expect(not loaded("libtorch_cpu"), "the OpenCV runtime or truth loaded LibTorch")
expect(xg.predictor.load({ method = "search", model = model_dir }):runtime() == "torch", "the default runtime")
expect(loaded("libtorch_cpu"), "the LibTorch predictor did not load LibTorch")
expect(type(xg.predictor.train) == "function" and type(xg.predictor.meta) == "function",
  "the model plugin did not add train and meta to xg.predictor")
expect(type(xg.model.load) == "function" and type(xg.grconvnet.load) == "function",
  "the model plugin did not fill xg.model and xg.grconvnet")
expect(not loaded("libmujoco"), "the model plugin loaded MuJoCo")
-- Rendering still works with LibTorch loaded first (its symbols must not replace OSMesa's).
expect(not loaded("libOSMesa"), "OSMesa loaded before anything was rendered")
local scene = xg.scene.synthetic({ seed = 3, split = "test", camera = false })
expect(loaded("libOSMesa"), "rendering did not load OSMesa")
local highest = 0
for v = 0, scene:height() - 1, 2 do
  for u = 0, scene:width() - 1, 2 do highest = math.max(highest, scene:height_mm(u, v) or 0) end
end
expect(highest > 5, ("a render after LibTorch has no heights (highest %.2f mm)"):format(highest))
local n = 0
for _ in pairs(sim) do n = n + 1 end  -- pairs() on a stub loads it too
expect(n > 0 and loaded("libmujoco"), "pairs(xg.sim) did not load the physics")

-- Functions a plugin adds to a base module: the stub calls the real one (its error included).
local ok, err = pcall(xg.scene.from_rgbd, { depth = work .. "/missing.tiff", camera = work .. "/missing.json" })
expect(not ok and tostring(err):find("missing", 1, true), "xg.scene.from_rgbd stub: " .. tostring(err))
expect(loaded("libxgrasp_lua_cloud"), "xg.scene.from_rgbd did not load the cloud plugin")

-- The docs list every plugin's module.
local names = {}
for _, s in ipairs(xg.docs().sections) do names[s.name] = true end
for _, m in ipairs({ "xg.model", "xg.predictor", "xg.grconvnet", "xg.sim", "xg.cloud", "xg.window" }) do
  expect(names[m], "xg.docs() lacks " .. m)
end
print("test_lazy_plugins: ok")
