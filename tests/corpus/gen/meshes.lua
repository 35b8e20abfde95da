-- Meshes for `xgrasp scene --mesh` (assimp in the jail): a 40 mm cube in every format, then
-- flipped bytes, bad indices, truncation, NaN/inf vertices, huge counts, deep nesting, empty
-- files, zero-size objects and wrong units.
return function(L, root)
  local c = L.category(root, "meshes", "object meshes through xgrasp scene --mesh")
  local S = 40
  local V = { { 0, 0, 0 }, { S, 0, 0 }, { S, S, 0 }, { 0, S, 0 }, { 0, 0, S }, { S, 0, S }, { S, S, S }, { 0, S, S } }
  local F = { { 1, 3, 2 }, { 1, 4, 3 }, { 5, 6, 7 }, { 5, 7, 8 }, { 1, 2, 6 }, { 1, 6, 5 },
    { 2, 3, 7 }, { 2, 7, 6 }, { 3, 4, 8 }, { 3, 8, 7 }, { 4, 1, 5 }, { 4, 5, 8 } }

  local function fmtv(x) return type(x) == "string" and x or ("%g"):format(x) end
  local function obj(verts, faces, extra)
    local t = { "# cube" }
    for _, v in ipairs(verts) do t[#t + 1] = "v " .. fmtv(v[1]) .. " " .. fmtv(v[2]) .. " " .. fmtv(v[3]) end
    for _, f in ipairs(faces) do t[#t + 1] = "f " .. table.concat(f, " ") end
    return table.concat(t, "\n") .. "\n" .. (extra or "")
  end
  local function with(verts, k, v)
    local out = {}
    for i, p in ipairs(verts) do out[i] = i == k and v or p end
    return out
  end
  local function scaled(s)
    local out = {}
    for i, p in ipairs(V) do out[i] = { p[1] * s, p[2] * s, p[3] * s } end
    return out
  end
  local function normal(a, b, d)
    local u = { b[1] - a[1], b[2] - a[2], b[3] - a[3] }
    local w = { d[1] - a[1], d[2] - a[2], d[3] - a[3] }
    local n = { u[2] * w[3] - u[3] * w[2], u[3] * w[1] - u[1] * w[3], u[1] * w[2] - u[2] * w[1] }
    local l = math.sqrt(n[1] ^ 2 + n[2] ^ 2 + n[3] ^ 2)
    if l == 0 then return { 0, 0, 0 } end
    return { n[1] / l, n[2] / l, n[3] / l }
  end
  local function stl_ascii(verts, faces)
    local t = { "solid cube" }
    for _, f in ipairs(faces) do
      local a, b, d = verts[f[1]], verts[f[2]], verts[f[3]]
      local n = normal(a, b, d)
      t[#t + 1] = ("facet normal %g %g %g\nouter loop"):format(n[1], n[2], n[3])
      for _, p in ipairs({ a, b, d }) do t[#t + 1] = "vertex " .. fmtv(p[1]) .. " " .. fmtv(p[2]) .. " " .. fmtv(p[3]) end
      t[#t + 1] = "endloop\nendfacet"
    end
    return table.concat(t, "\n") .. "\nendsolid cube\n"
  end
  local function stl_binary(verts, faces, count, header)
    local t = { (header or "binary cube"):sub(1, 80) .. ("\0"):rep(80 - #(header or "binary cube")), string.pack("<I4", count or #faces) }
    for _, f in ipairs(faces) do
      local a, b, d = verts[f[1]], verts[f[2]], verts[f[3]]
      local n = normal(a, b, d)
      t[#t + 1] = string.pack("<ffffffffffffI2", n[1], n[2], n[3], a[1], a[2], a[3], b[1], b[2], b[3], d[1], d[2], d[3], 0)
    end
    return table.concat(t)
  end
  local function ply_header(fmt, nv, nf, extra)
    return "ply\nformat " .. fmt .. " 1.0\nelement vertex " .. nv ..
        "\nproperty float x\nproperty float y\nproperty float z\n" .. (extra or "") ..
        "element face " .. nf .. "\nproperty list uchar int vertex_indices\nend_header\n"
  end
  local function ply_ascii(verts, faces, nv, nf)
    local t = { ply_header("ascii", nv or #verts, nf or #faces) }
    for _, v in ipairs(verts) do t[#t + 1] = fmtv(v[1]) .. " " .. fmtv(v[2]) .. " " .. fmtv(v[3]) .. "\n" end
    for _, f in ipairs(faces) do t[#t + 1] = "3 " .. (f[1] - 1) .. " " .. (f[2] - 1) .. " " .. (f[3] - 1) .. "\n" end
    return table.concat(t)
  end
  local function ply_binary(verts, faces, nv, nf)
    local t = { ply_header("binary_little_endian", nv or #verts, nf or #faces) }
    for _, v in ipairs(verts) do t[#t + 1] = string.pack("<fff", v[1], v[2], v[3]) end
    for _, f in ipairs(faces) do t[#t + 1] = string.pack("<Biii", 3, f[1] - 1, f[2] - 1, f[3] - 1) end
    return table.concat(t)
  end
  local function off(verts, faces, nv, nf)
    local t = { "OFF", (nv or #verts) .. " " .. (nf or #faces) .. " 0" }
    for _, v in ipairs(verts) do t[#t + 1] = fmtv(v[1]) .. " " .. fmtv(v[2]) .. " " .. fmtv(v[3]) end
    for _, f in ipairs(faces) do t[#t + 1] = "3 " .. (f[1] - 1) .. " " .. (f[2] - 1) .. " " .. (f[3] - 1) end
    return table.concat(t, "\n") .. "\n"
  end
  -- glTF 2.0 (metres): positions and uint16 indices in one buffer.
  local function gltf_bin(verts, faces, scale)
    local p, i = {}, {}
    for _, v in ipairs(verts) do p[#p + 1] = string.pack("<fff", v[1] * scale, v[2] * scale, v[3] * scale) end
    for _, f in ipairs(faces) do i[#i + 1] = string.pack("<I2I2I2", f[1] - 1, f[2] - 1, f[3] - 1) end
    return table.concat(p), table.concat(i)
  end
  local function gltf_json(o)
    local pos, idx = gltf_bin(V, F, 0.001)
    local buf = pos .. idx
    local uri = o.uri or ("data:application/octet-stream;base64," .. L.base64(buf))
    local nodes = o.nodes or '[{"mesh":0}]'
    return ('{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":%s,' ..
      '"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],' ..
      '"accessors":[{"bufferView":0,"componentType":5126,"count":%d,"type":"VEC3","min":[0,0,0],"max":[0.04,0.04,0.04]},' ..
      '{"bufferView":1,"componentType":5123,"count":%d,"type":"SCALAR"}],' ..
      '"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":%d},{"buffer":0,"byteOffset":%d,"byteLength":%d}],' ..
      '"buffers":[{%s"byteLength":%d}]}'):format(nodes, o.count or 8, o.icount or 36, #pos, #pos, #idx,
      o.no_uri and "" or ('"uri":"' .. uri .. '",'), o.bytes or #buf)
  end
  local function glb(o)
    local pos, idx = gltf_bin(V, F, 0.001)
    local bin = pos .. idx
    local json = gltf_json({ no_uri = true, count = o.count, nodes = o.nodes })
    json = json .. (" "):rep((4 - #json % 4) % 4)
    bin = bin .. ("\0"):rep((4 - #bin % 4) % 4)
    local body = string.pack("<I4", #json) .. "JSON" .. json .. string.pack("<I4", o.binlen or #bin) .. "BIN\0" .. bin
    return "glTF" .. string.pack("<I4I4", 2, o.length or (12 + #body)) .. body
  end
  local function dae(o)
    local pts, idx = {}, {}
    for _, v in ipairs(o.verts or V) do pts[#pts + 1] = fmtv(v[1]) .. " " .. fmtv(v[2]) .. " " .. fmtv(v[3]) end
    for _, f in ipairs(F) do idx[#idx + 1] = (f[1] - 1) .. " " .. (f[2] - 1) .. " " .. (f[3] - 1) end
    if o.bad_index then idx[3] = "0 1 " .. o.bad_index end
    local node = o.node or '<node id="n"><instance_geometry url="#g"/></node>'
    return '<?xml version="1.0" encoding="utf-8"?>\n' ..
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">\n' ..
        '<asset><unit name="millimeter" meter="' .. (o.meter or "0.001") .. '"/><up_axis>Z_UP</up_axis></asset>\n' ..
        '<library_geometries><geometry id="g"><mesh>\n' ..
        '<source id="p"><float_array id="pa" count="' .. (o.count or 24) .. '">' .. table.concat(pts, " ") .. '</float_array>\n' ..
        '<technique_common><accessor source="#pa" count="' .. (o.acount or 8) .. '" stride="3"><param name="X" type="float"/>' ..
        '<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>\n' ..
        '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>\n' ..
        '<triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>' .. table.concat(idx, " ") .. '</p></triangles>\n' ..
        '</mesh></geometry></library_geometries>\n' .. (o.library_nodes or "") ..
        '<library_visual_scenes><visual_scene id="s">' .. node .. '</visual_scene></library_visual_scenes>\n' ..
        '<scene><instance_visual_scene url="#s"/></scene>\n</COLLADA>\n'
  end

  local function scene(id, expect, file, units, extra)
    local u = units and (" --units " .. units) or ""
    c:case(id, expect, expect == "refused" and file or "-", "{x} scene --mesh {d}/" .. file .. u .. (extra or "") .. " --out {o}")
  end
  local function add(id, expect, file, bytes, units, extra)
    c:file(file, bytes)
    scene(id, expect, file, units, extra)
  end

  -- Valid cubes in every format (accepted).
  local good_obj = obj(V, F)
  add("obj-cube", "accepted", "cube.obj", good_obj, "mm")
  add("stl-ascii-cube", "accepted", "cube-ascii.stl", stl_ascii(V, F), "mm")
  local good_stl = stl_binary(V, F)
  add("stl-binary-cube", "accepted", "cube-binary.stl", good_stl, "mm")
  add("ply-ascii-cube", "accepted", "cube-ascii.ply", ply_ascii(V, F), "mm")
  local good_ply = ply_binary(V, F)
  add("ply-binary-cube", "accepted", "cube-binary.ply", good_ply, "mm")
  add("off-cube", "accepted", "cube.off", off(V, F), "mm")
  local good_gltf = gltf_json({})
  add("gltf-cube", "accepted", "cube.gltf", good_gltf)
  local good_glb = glb({})
  add("glb-cube", "accepted", "cube.glb", good_glb)
  local good_dae = dae({})
  add("dae-cube", "accepted", "cube.dae", good_dae)
  -- Odd but valid.
  add("obj-negative-indices", "accepted", "relative.obj",
    obj(V, {}, table.concat((function()
      local t = {}
      for _, f in ipairs(F) do t[#t + 1] = ("f %d %d %d"):format(f[1] - 9, f[2] - 9, f[3] - 9) end
      return t
    end)(), "\n") .. "\n"), "mm")
  add("obj-missing-mtl", "accepted", "mtl.obj", "mtllib gone.mtl\nusemtl red\n" .. good_obj, "mm")
  add("stl-binary-solid-header", "accepted", "solid-header.stl", stl_binary(V, F, nil, "solid but binary"), "mm")

  -- Empty, random and missing.
  for _, ext in ipairs({ "obj", "stl", "ply", "glb", "dae" }) do
    add("empty-" .. ext, "refused", "empty." .. ext, "", ext ~= "gltf" and ext ~= "glb" and ext ~= "dae" and "mm" or nil)
  end
  local r = L.random(7)
  for _, ext in ipairs({ "obj", "glb", "dae" }) do
    add("random-" .. ext, "refused", "random." .. ext, r.bytes(600), (ext ~= "glb" and ext ~= "dae") and "mm" or nil)
  end
  scene("missing-file", "refused", "no-such-mesh.obj", "mm")
  c:file("folder.obj/.keep", "")
  scene("folder-as-mesh", "refused", "folder.obj", "mm")

  -- OBJ.
  add("obj-index-out-of-range", "refused", "index99.obj", obj(V, { { 1, 2, 99 }, table.unpack(F, 2) }), "mm")
  add("obj-nan-vertex", "refused", "nan.obj", obj(with(V, 3, { "nan", 40, 0 }), F), "mm")
  add("obj-no-faces", "refused", "no-faces.obj", obj(V, {}), "mm")
  add("obj-zero-size", "refused", "point.obj", obj({ { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 }, { 5, 5, 5 } }, F), "mm")
  add("obj-flat", "refused", "flat.obj", obj({ { 0, 0, 0 }, { 40, 0, 0 }, { 40, 40, 0 }, { 0, 40, 0 }, { 0, 0, 0 }, { 40, 0, 0 }, { 40, 40, 0 }, { 0, 40, 0 } }, F), "mm")
  -- OBJ has no counts: a file cut short is a smaller mesh, nothing to detect.
  add("obj-truncated", "accepted", "truncated.obj", good_obj:sub(1, #good_obj - 9), "mm")
  add("obj-huge-coordinates", "refused", "huge.obj", obj(with(V, 7, { 1e30, 1e30, 1e30 }), F), "mm")
  add("obj-tiny", "refused", "tiny.obj", obj(scaled(1e-4), F), "mm")
  c:case("obj-wrong-units-m", "refused", "cube.obj", "{x} scene --mesh {d}/cube.obj --units m --out {o}")
  c:case("obj-scale-zero", "refused", "--scale", "{x} scene --mesh {d}/cube.obj --units mm --scale 0 --out {o}")

  -- STL.
  local good_ascii_stl = stl_ascii(V, F)
  add("stl-ascii-truncated", "refused", "truncated-ascii.stl", good_ascii_stl:sub(1, #good_ascii_stl // 2), "mm")
  add("stl-binary-count-huge", "refused", "count-huge.stl", L.set(good_stl, 81, string.pack("<I4", 0xFFFFFFFF)), "mm")
  add("stl-binary-truncated", "refused", "truncated-binary.stl", good_stl:sub(1, 84 + 50 * 5 + 17), "mm")

  -- PLY.
  local hdr = #ply_header("binary_little_endian", 8, 12)
  add("ply-flip-vertex-count", "refused", "flip-count.ply", (good_ply:gsub("element vertex 8", "element vertex 9", 1)), "mm")
  add("ply-flip-face-list-count", "refused", "flip-list.ply", L.flip(good_ply, hdr + 8 * 12 + 1, 0x80), "mm")
  add("ply-flip-face-index", "refused", "flip-index.ply", L.flip(good_ply, hdr + 8 * 12 + 5, 0x40), "mm")
  add("ply-negative-index", "refused", "negative-index.ply", ply_binary(V, { { 1, 2, -4 }, table.unpack(F, 2) }), "mm")
  add("ply-index-out-of-range", "refused", "index-range.ply", ply_binary(V, { { 1, 2, 1001 }, table.unpack(F, 2) }), "mm")
  add("ply-binary-truncated", "refused", "truncated-binary.ply", good_ply:sub(1, hdr + 8 * 12 + 13 * 4), "mm")
  local good_ascii_ply = ply_ascii(V, F)
  add("ply-ascii-truncated", "refused", "truncated-ascii.ply", good_ascii_ply:sub(1, #good_ascii_ply - 30), "mm")
  add("ply-huge-vertex-count", "refused", "huge-count.ply", ply_binary(V, F, 2000000000), "mm")
  add("ply-wrapped-count", "refused", "wrapped-count.ply", ply_binary(V, F, "4294967304"), "mm")
  add("ply-nan-vertex", "refused", "nan.ply", ply_binary(with(V, 2, { 0 / 0, 0, 0 }), F), "mm")
  add("ply-bad-format", "refused", "bad-format.ply", (good_ply:gsub("binary_little_endian", "binary_middle_endian", 1)), "mm")

  -- OFF.
  local good_off = off(V, F)
  add("off-index-out-of-range", "refused", "index.off", off(V, { { 1, 2, 50 }, table.unpack(F, 2) }), "mm")
  add("off-huge-counts", "refused", "huge.off", off(V, F, 999999999, 999999999), "mm")

  -- glTF and GLB.
  add("gltf-bad-json", "refused", "bad-json.gltf", good_gltf:sub(1, 200))
  add("gltf-short-buffer", "refused", "short-buffer.gltf", gltf_json({ bytes = 100000 }))
  add("gltf-count-huge", "refused", "count-huge.gltf", gltf_json({ count = 100000000 }))
  add("gltf-node-cycle", "refused", "node-cycle.gltf", gltf_json({ nodes = '[{"mesh":0,"children":[1]},{"children":[0]}]' }))
  do
    local t = {}
    for k = 0, 9998 do t[#t + 1] = ('{"children":[%d]}'):format(k + 1) end
    t[#t + 1] = '{"mesh":0}'
    -- A deep node chain is valid glTF: it loads (in the jail, so a deeper one cannot crash xgrasp).
    add("gltf-deep-nodes", "accepted", "deep-nodes.gltf", gltf_json({ nodes = "[" .. table.concat(t, ",") .. "]" }))
  end
  add("glb-truncated", "refused", "truncated.glb", good_glb:sub(1, #good_glb - 40))
  add("glb-length-lies", "refused", "length-lies.glb", glb({ length = 0x7FFFFFFF }))
  add("glb-bin-length-huge", "refused", "bin-huge.glb", glb({ binlen = 0x7FFFFFF0 }))

  -- COLLADA.
  add("dae-truncated", "refused", "truncated.dae", good_dae:sub(1, #good_dae // 2))
  add("dae-count-lies", "refused", "count-lies.dae", dae({ count = 24000000 }))
  add("dae-index-out-of-range", "refused", "index.dae", dae({ bad_index = 77 }))
  add("dae-unit-zero", "refused", "unit-zero.dae", dae({ meter = "0" }))
  do
    local open, close = {}, {}
    for k = 1, 10000 do
      open[k] = '<node id="d' .. k .. '">'
      close[k] = "</node>"
    end
    add("dae-deep-nodes", "refused", "deep-nodes.dae",
      dae({ node = table.concat(open) .. '<instance_geometry url="#g"/>' .. table.concat(close) }))
  end
  add("dae-node-cycle", "refused", "node-cycle.dae",
    dae({ library_nodes = '<library_nodes><node id="a"><instance_node url="#b"/></node><node id="b"><instance_node url="#a"/></node></library_nodes>\n',
      node = '<node id="n"><instance_geometry url="#g"/><instance_node url="#a"/></node>' }))
  return c
end
