local w, d = ...
local data = w .. '/out/data'
local objects = {
  image = xg.image.load(data .. "/img.png"),
  gripper = xg.gripper.load("2f-v1"),
  cloud = xg.cloud.load(data .. "/cloud.pcd"),
  object = xg.object.procedural("box", 1),
  scene = xg.scene.synthetic{ seed = 1, size_px = 64 },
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
