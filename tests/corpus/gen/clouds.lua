-- Point clouds for `xgrasp scene --cloud` (header checks, then PCL in the jail): a table with a
-- box seen from 0.6 m as PCD (ascii, binary, binary_compressed) and PLY, then headers that lie,
-- counts that wrap, truncated data, NaN points.
return function(L, root)
  local c = L.category(root, "clouds", "point clouds through xgrasp scene --cloud")
  local W, H = 24, 18
  local P = {}
  for v = 0, H - 1 do
    for u = 0, W - 1 do
      local x, y = (u - 11.5) * 0.0125, (v - 8.5) * 0.0125
      local z = (math.abs(x) < 0.04 and math.abs(y) < 0.04) and 0.55 or 0.6
      P[#P + 1] = { x, y, z }
    end
  end
  local function fmt(x) return type(x) == "string" and x or ("%.5g"):format(x) end
  local function pcd_header(o)
    return table.concat({
      "# .PCD v0.7 - Point Cloud Data file format",
      "VERSION 0.7",
      "FIELDS " .. (o.fields or "x y z"),
      "SIZE " .. (o.size or "4 4 4"),
      "TYPE " .. (o.type or "F F F"),
      "COUNT " .. (o.count or "1 1 1"),
      "WIDTH " .. (o.width or W),
      "HEIGHT " .. (o.height or H),
      "VIEWPOINT 0 0 0 1 0 0 0",
      "POINTS " .. (o.points or W * H),
      "DATA " .. (o.data or "ascii"),
    }, "\n") .. "\n"
  end
  local function pts(o)
    local out = {}
    for i, p in ipairs(P) do out[i] = (o and o[i]) or p end
    return out
  end
  local function pcd_ascii(o, points)
    local t = { pcd_header(o) }
    for _, p in ipairs(points or P) do t[#t + 1] = fmt(p[1]) .. " " .. fmt(p[2]) .. " " .. fmt(p[3]) .. "\n" end
    return table.concat(t)
  end
  local function pcd_binary(o, points)
    o.data = o.data or "binary"
    local t = { pcd_header(o) }
    for _, p in ipairs(points or P) do t[#t + 1] = string.pack("<fff", p[1], p[2], p[3]) end
    return table.concat(t)
  end
  local function soa(points)
    local t = {}
    for k = 1, 3 do
      for _, p in ipairs(points or P) do t[#t + 1] = string.pack("<f", p[k]) end
    end
    return table.concat(t)
  end
  local function pcd_compressed(o)
    o.data = "binary_compressed"
    local raw = soa(o.points)
    local z = L.lzf(raw)
    return pcd_header(o) .. string.pack("<I4I4", o.csize or #z, o.usize or #raw) .. (o.body or z)
  end
  local function ply_cloud(kind, o)
    o = o or {}
    local t = { "ply\nformat " .. kind .. " 1.0\nelement vertex " .. (o.n or #P) .. "\n" ..
      (o.props or "property float x\nproperty float y\nproperty float z\n") .. "end_header\n" }
    for _, p in ipairs(o.points or P) do
      if kind == "ascii" then
        t[#t + 1] = fmt(p[1]) .. " " .. fmt(p[2]) .. " " .. fmt(p[3]) .. "\n"
      else
        t[#t + 1] = string.pack(kind == "binary_big_endian" and ">fff" or "<fff", p[1], p[2], p[3])
      end
    end
    return table.concat(t)
  end
  local function add(id, expect, file, bytes, cmd)
    c:file(file, bytes)
    c:case(id, expect, expect == "refused" and file or "-", (cmd or "{x} scene --cloud {d}/F --out {o}"):gsub("F", file, 1))
  end

  -- Valid clouds (accepted).
  local good_ascii = pcd_ascii({})
  add("pcd-ascii", "accepted", "ascii.pcd", good_ascii)
  local good_binary = pcd_binary({})
  add("pcd-binary", "accepted", "binary.pcd", good_binary)
  local good_compressed = pcd_compressed({})
  add("pcd-compressed", "accepted", "compressed.pcd", good_compressed)
  add("pcd-unorganised", "accepted", "unorganised.pcd", pcd_ascii({ width = W * H, height = 1 }))
  add("pcd-some-nan", "accepted", "some-nan.pcd", pcd_ascii({}, pts({ [1] = { "nan", "nan", "nan" }, [30] = { "nan", "nan", "nan" } })))
  add("pcd-extra-field", "accepted", "intensity.pcd", (function()
    local t = { pcd_header({ fields = "x y z intensity", size = "4 4 4 4", type = "F F F F", count = "1 1 1 1" }) }
    for _, p in ipairs(P) do t[#t + 1] = fmt(p[1]) .. " " .. fmt(p[2]) .. " " .. fmt(p[3]) .. " 7\n" end
    return table.concat(t)
  end)())
  add("ply-ascii", "accepted", "ascii.ply", ply_cloud("ascii"))
  add("ply-binary", "accepted", "binary.ply", ply_cloud("binary_little_endian"))
  add("ply-big-endian", "accepted", "big-endian.ply", ply_cloud("binary_big_endian"))
  add("predict-pcd", "accepted:3", "predict.pcd", good_binary, "{x} predict --cloud {d}/F --gripper 2f-v1 --out {o}")

  -- Empty, random, missing.
  local r = L.random(11)
  add("pcd-empty", "refused", "empty.pcd", "")
  add("ply-empty", "refused", "empty.ply", "")
  add("pcd-random", "refused", "random.pcd", r.bytes(2000))
  add("ply-random", "refused", "random.ply", "ply\n" .. r.bytes(2000))
  c:case("missing-file", "refused", "gone.pcd", "{x} scene --cloud {d}/gone.pcd --out {o}")
  add("pcd-header-only", "refused", "header-only.pcd", pcd_header({}))
  add("unknown-extension", "refused", "cloud.xyz", good_ascii)

  -- PCD headers that lie or wrap.
  add("pcd-points-more", "refused", "points-more.pcd", pcd_ascii({ points = W * H + 50, width = W * H + 50, height = 1 }))
  add("pcd-points-huge", "refused", "points-huge.pcd", pcd_binary({ points = "4611686018427387904", width = "4611686018427387904", height = 1 }))
  add("pcd-points-wrap-u32", "refused", "points-wrap.pcd", pcd_binary({ points = 4294967296 + W * H, width = 4294967296 + W * H, height = 1 }))
  add("pcd-count-wrap", "refused", "count-wrap.pcd", pcd_binary({ count = "2305843009213693952 1 1" }))
  add("pcd-width-height-mismatch", "refused", "wh-mismatch.pcd", pcd_ascii({ width = 20, height = 20 }))
  add("pcd-width-zero", "refused", "width-zero.pcd", pcd_ascii({ width = 0 }))
  add("pcd-height-negative", "refused", "height-negative.pcd", pcd_ascii({ height = -18 }))
  add("pcd-size-three", "refused", "size-three.pcd", pcd_binary({ size = "3 3 3" }))
  add("pcd-type-unknown", "refused", "type-unknown.pcd", pcd_ascii({ type = "Q Q Q" }))
  add("pcd-no-x", "refused", "no-x.pcd", pcd_ascii({ fields = "a y z" }))
  add("pcd-fields-size-mismatch", "refused", "fields-size.pcd", pcd_binary({ size = "4 4" }))
  add("pcd-data-unknown", "refused", "data-unknown.pcd", pcd_ascii({ data = "zip" }))
  add("pcd-ascii-truncated", "refused", "truncated-ascii.pcd", good_ascii:sub(1, #good_ascii - 900))
  add("pcd-binary-truncated", "refused", "truncated-binary.pcd", good_binary:sub(1, #good_binary - 100))
  add("pcd-ascii-words", "refused", "words.pcd", pcd_ascii({}, pts({ [5] = { "one", "two", "three" } })))
  add("pcd-ascii-extra-column", "refused", "extra-column.pcd", pcd_ascii({}, pts({ [5] = { 0, 0, "0.6 9 9" } })))
  add("pcd-all-nan", "refused", "all-nan.pcd", pcd_ascii({}, (function()
    local t = {}
    for i = 1, #P do t[i] = { "nan", "nan", "nan" } end
    return t
  end)()))
  add("pcd-one-point", "refused", "one-point.pcd", pcd_ascii({ points = 1, width = 1, height = 1 }, { P[1] }))
  add("pcd-flipped-header", "refused", "flipped-header.pcd", L.flip(good_binary, good_binary:find("POINTS") + 8, 0x08))

  -- binary_compressed.
  add("pcd-compressed-truncated", "refused", "compressed-truncated.pcd", good_compressed:sub(1, #good_compressed - 200))
  add("pcd-compressed-size-lies", "refused", "compressed-size.pcd", pcd_compressed({ csize = 0x7FFFFFF0 }))
  add("pcd-compressed-usize-huge", "refused", "compressed-usize.pcd", pcd_compressed({ usize = 0xFFFFFFF0 }))
  add("pcd-compressed-usize-small", "refused", "compressed-usize-small.pcd", pcd_compressed({ usize = 100 }))
  add("pcd-compressed-bad-backref", "refused", "compressed-backref.pcd", pcd_compressed({ body = "\xE0\xFF\xFF" .. ("\0"):rep(60) , csize = 63 }))
  add("pcd-compressed-garbage", "refused", "compressed-garbage.pcd", pcd_compressed({ body = r.bytes(400), csize = 400 }))

  -- PLY clouds.
  local good_ply = ply_cloud("binary_little_endian")
  add("ply-count-huge", "refused", "count-huge.ply", ply_cloud("binary_little_endian", { n = 200000000 }))
  add("ply-count-wrap", "refused", "count-wrap.ply", ply_cloud("binary_little_endian", { n = "4294967728" }))
  add("ply-count-more", "refused", "count-more.ply", ply_cloud("ascii", { n = #P + 10 }))
  add("ply-binary-truncated", "refused", "truncated-binary.ply", good_ply:sub(1, #good_ply - 77))
  add("ply-format-unknown", "refused", "format-unknown.ply", ply_cloud("binary_sideways_endian"))
  add("ply-list-property", "refused", "list.ply", ply_cloud("binary_little_endian", { props = "property list uchar int x\nproperty float y\nproperty float z\n" }))
  add("ply-no-x", "refused", "no-x.ply", ply_cloud("ascii", { props = "property float a\nproperty float y\nproperty float z\n" }))
  add("ply-type-unknown", "refused", "type-unknown.ply", ply_cloud("ascii", { props = "property quad x\nproperty float y\nproperty float z\n" }))
  add("ply-all-nan", "refused", "all-nan.ply", ply_cloud("binary_little_endian", { points = (function()
    local t = {}
    for i = 1, #P do t[i] = { 0 / 0, 0 / 0, 0 / 0 } end
    return t
  end)() }))
  add("ply-no-end-header", "refused", "no-end-header.ply", (good_ply:gsub("end_header\n", "", 1)))
  add("predict-pcd-wrap", "refused", "predict-wrap.pcd", pcd_binary({ count = "2305843009213693952 1 1" }),
    "{x} predict --cloud {d}/F --gripper 2f-v1 --out {o}")
  add("predict-ply-huge", "refused", "predict-huge.ply", ply_cloud("binary_little_endian", { n = 200000000 }),
    "{x} predict --cloud {d}/F --gripper 2f-v1 --out {o}")
  return c
end
