-- Objects from mesh files: xgrasp scene / predict / sim --mesh in every common format and unit,
-- unit mistakes refused with the measured size, an empty scene is exit 3 for predict.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local out = H.work .. "/mesh"
xg.fs.mkdir(out)

-- A 40 x 30 x 20 mm box, base at z = 0, in `unit` (metres per file unit), in each format.
local SIZE = { 40, 30, 20 }
local function corners(unit)
  local c = {}
  for k = 0, 7 do
    c[#c + 1] = { ((k & 1) == 1 and 0.5 or -0.5) * SIZE[1] / 1000 / unit,
                  ((k & 2) == 2 and 0.5 or -0.5) * SIZE[2] / 1000 / unit,
                  ((k & 4) == 4 and 1 or 0) * SIZE[3] / 1000 / unit }
  end
  return c
end
-- Outward-facing triangles (0-based corner indices).
local TRIS = { { 0, 2, 1 }, { 1, 2, 3 }, { 4, 5, 6 }, { 5, 7, 6 }, { 0, 1, 4 }, { 1, 5, 4 },
               { 2, 6, 3 }, { 3, 6, 7 }, { 0, 4, 2 }, { 2, 4, 6 }, { 1, 3, 5 }, { 3, 7, 5 } }

local function fmt3(v) return ("%.9g %.9g %.9g"):format(v[1], v[2], v[3]) end

local writers = {}
function writers.obj(c)
  local t = {}
  for _, v in ipairs(c) do t[#t + 1] = "v " .. fmt3(v) end
  for _, f in ipairs(TRIS) do t[#t + 1] = ("f %d %d %d"):format(f[1] + 1, f[2] + 1, f[3] + 1) end
  return table.concat(t, "\n") .. "\n"
end
function writers.stl(c)
  local t = { "solid box" }
  for _, f in ipairs(TRIS) do
    t[#t + 1] = "facet normal 0 0 0\nouter loop"
    for k = 1, 3 do t[#t + 1] = "vertex " .. fmt3(c[f[k] + 1]) end
    t[#t + 1] = "endloop\nendfacet"
  end
  return table.concat(t, "\n") .. "\nendsolid box\n"
end
function writers.ply(c)
  local t = { "ply", "format ascii 1.0", "element vertex 8", "property float x", "property float y",
    "property float z", "element face 12", "property list uchar int vertex_indices", "end_header" }
  for _, v in ipairs(c) do t[#t + 1] = fmt3(v) end
  for _, f in ipairs(TRIS) do t[#t + 1] = ("3 %d %d %d"):format(f[1], f[2], f[3]) end
  return table.concat(t, "\n") .. "\n"
end
function writers.off(c)
  local t = { "OFF", "8 12 0" }
  for _, v in ipairs(c) do t[#t + 1] = fmt3(v) end
  for _, f in ipairs(TRIS) do t[#t + 1] = ("3 %d %d %d"):format(f[1], f[2], f[3]) end
  return table.concat(t, "\n") .. "\n"
end
-- COLLADA with its unit declared: `unit` metres per file unit.
function writers.dae(c, unit)
  local pos, idx = {}, {}
  for _, v in ipairs(c) do pos[#pos + 1] = fmt3(v) end
  for _, f in ipairs(TRIS) do idx[#idx + 1] = ("%d %d %d"):format(f[1], f[2], f[3]) end
  return ([[<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="u" meter="%s"/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="box" name="box"><mesh>
<source id="p"><float_array id="pa" count="24">%s</float_array>
<technique_common><accessor source="#pa" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>%s</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#box"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
]]):format(("%.9g"):format(unit), table.concat(pos, " "), table.concat(idx, " "))
end
local function gltf_parts(c)
  local bin = {}
  for _, v in ipairs(c) do bin[#bin + 1] = string.pack("<fff", v[1], v[2], v[3]) end
  for _, f in ipairs(TRIS) do bin[#bin + 1] = string.pack("<HHH", f[1], f[2], f[3]) end
  bin = table.concat(bin)
  local lo, hi = { 1e9, 1e9, 1e9 }, { -1e9, -1e9, -1e9 }
  for _, v in ipairs(c) do
    for k = 1, 3 do lo[k] = math.min(lo[k], v[k]); hi[k] = math.max(hi[k], v[k]) end
  end
  local json = function(uri)
    return ([[{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{%s"byteLength":%d}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":96},{"buffer":0,"byteOffset":96,"byteLength":72}],
"accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[%s],"max":[%s]},
{"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}]}]]):format(uri, #bin,
      ("%.9g,%.9g,%.9g"):format(lo[1], lo[2], lo[3]), ("%.9g,%.9g,%.9g"):format(hi[1], hi[2], hi[3]))
  end
  return bin, json
end
local B64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
local function base64(s)
  local t = {}
  for i = 1, #s, 3 do
    local a, b, c = s:byte(i, i + 2)
    local n = (a << 16) | ((b or 0) << 8) | (c or 0)
    for k = 3, 0, -1 do
      local idx = (n >> (6 * k)) & 63
      t[#t + 1] = B64:sub(idx + 1, idx + 1)
    end
    if not b then t[#t] = "="; t[#t - 1] = "=" elseif not c then t[#t] = "=" end
  end
  return table.concat(t)
end
function writers.gltf(c)
  local bin, json = gltf_parts(c)
  return json('"uri":"data:application/octet-stream;base64,' .. base64(bin) .. '",')
end
function writers.glb(c)
  local bin, json = gltf_parts(c)
  local j = json("")
  while #j % 4 ~= 0 do j = j .. " " end
  while #bin % 4 ~= 0 do bin = bin .. "\0" end
  local total = 12 + 8 + #j + 8 + #bin
  return string.pack("<c4I4I4", "glTF", 2, total) .. string.pack("<I4c4", #j, "JSON") .. j ..
    string.pack("<I4c4", #bin, "BIN\0") .. bin
end
-- 3DS: main chunk > editor > named object > triangle mesh > vertex and face lists.
writers["3ds"] = function(c)
  local function chunk(id, body) return string.pack("<I2I4", id, 6 + #body) .. body end
  local verts = { string.pack("<I2", #c) }
  for _, v in ipairs(c) do verts[#verts + 1] = string.pack("<fff", v[1], v[2], v[3]) end
  local faces = { string.pack("<I2", #TRIS) }
  for _, f in ipairs(TRIS) do faces[#faces + 1] = string.pack("<I2I2I2I2", f[1], f[2], f[3], 0) end
  local mesh = chunk(0x4100, chunk(0x4110, table.concat(verts)) .. chunk(0x4120, table.concat(faces)))
  local object = chunk(0x4000, "box\0" .. mesh)
  return chunk(0x4D4D, chunk(0x0002, string.pack("<I4", 3)) .. chunk(0x3D3D, object))
end

local function write_box(ext, unit, name)
  local path = ("%s/%s.%s"):format(out, name or ("box-" .. ext), ext)
  local f = assert(io.open(path, "wb"))
  f:write(writers[ext](corners(unit), unit))
  f:close()
  return path
end

local UNITS = { mm = 0.001, cm = 0.01, m = 1.0 }
local function expect_box(stdout, file)
  local x, y, z = stdout:match("mesh      [^\n]-: ([%d.]+) x ([%d.]+) x ([%d.]+) mm")
  H.expect(x, "no mesh line for " .. file .. "\n" .. stdout)
  local got = { tonumber(x), tonumber(y), tonumber(z) }
  table.sort(got)
  local want = { SIZE[1], SIZE[2], SIZE[3] }
  table.sort(want)
  for k = 1, 3 do
    H.expect(math.abs(got[k] - want[k]) < 0.05, ("%s: size %s x %s x %s mm"):format(file, x, y, z))
  end
end

-- Formats that do not say their unit: every unit, with --units.
for _, ext in ipairs({ "obj", "stl", "ply", "off", "3ds" }) do
  for unit, m in pairs(UNITS) do
    local file = write_box(ext, m, ("box-%s-%s"):format(ext, unit))
    local dir = ("%s/scene-%s-%s"):format(out, ext, unit)
    local stdout = H.expect_run(0, "object    1", "scene", "--mesh", file, "--units", unit, "--pose", "0", "--out", dir)
    expect_box(stdout, file)
    local s = xg.scene.load(dir)
    H.expect(#s:objects() == 1 and s:objects()[1].pixels > 200, file .. ": object on the table")
    -- The box rests on its largest face: its top is 20 mm up.
    local o = s:objects()[1]
    H.expect(o.pixels * 1.5 * 1.5 > 0.8 * 40 * 30, file .. ": footprint of the 40 x 30 face")
    -- Without --units: refused, naming the file.
    H.expect_run(2, "--units mm|cm|m is required for '" .. file .. "'", "scene", "--mesh", file, "--out", dir)
  end
end
-- Formats that say their unit: no --units needed (glTF is metres; DAE carries <unit>).
for _, case in ipairs({ { "gltf", 1.0 }, { "glb", 1.0 }, { "dae", 0.001 }, { "dae", 0.01 }, { "dae", 1.0 } }) do
  local ext, m = case[1], case[2]
  local file = write_box(ext, m, ("box-%s-%g"):format(ext, m))
  local stdout = H.expect_run(0, "object    1", "scene", "--mesh", file, "--out", out .. "/scene-" .. ext)
  expect_box(stdout, file)
end

-- Unit mistakes: a millimetre file read as metres (40 m across), a metre file read as
-- millimetres (0.04 mm): refused with the measured size and the likely unit.
local mm_file = out .. "/box-obj-mm.obj"
H.expect_run(2, "40000 mm across at --units m", "scene", "--mesh", mm_file, "--units", "m", "--out", out .. "/bad")
H.expect_run(2, "is the file in mm?", "scene", "--mesh", mm_file, "--units", "m", "--out", out .. "/bad")
local m_file = out .. "/box-obj-m.obj"
H.expect_run(2, "0.04 mm across at --units mm", "scene", "--mesh", m_file, "--units", "mm", "--out", out .. "/bad")
-- --force accepts the tiny object; predict on it finds no object pixels and exits 3.
H.expect_run(3, "no object pixels", "predict", "--mesh", m_file, "--units", "mm", "--force", "--gripper", "wsg50",
  "--out", out .. "/empty")
local empty = xg.json.read(out .. "/empty/grasp.json")
H.expect(empty.feasible == false and empty.message:find("no object pixels", 1, true), "grasp.json says why")

-- A cluttered scene from several files; random poses write one folder per draw.
H.expect_run(0, "object    2", "scene", "--mesh", mm_file, "--mesh", out .. "/box-stl-mm.stl", "--units", "mm",
  "--out", out .. "/two")
H.expect(#xg.scene.load(out .. "/two"):objects() == 2, "two objects")
H.expect_run(0, "pose-02", "scene", "--mesh", mm_file, "--units", "mm", "--random-poses", "3", "--out", out .. "/poses")
H.expect(#xg.fs.list(out .. "/poses") == 3, "three pose folders")

-- predict and sim on the same mesh scene.
H.expect_run(0, "grasp     wsg50", "predict", "--mesh", mm_file, "--units", "mm", "--pose", "0", "--gripper", "wsg50",
  "--out", out .. "/pred")
H.expect_run(0, "outcome", "sim", "--mesh", mm_file, "--units", "mm", "--pose", "0", "--grasp", out .. "/pred/grasp.json",
  "--out", out .. "/pred/sim.json")
H.expect_run(2, "give exactly one of --scene DIR and --mesh FILE", "sim", "--grasp", out .. "/pred/grasp.json")
print("mesh scenes: ok")
