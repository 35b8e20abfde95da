-- Jacquard and Cornell scene folders for `xgrasp scene --jacquard` / `--cornell`: a small valid
-- scene of each, then bad grasp text files, off-image coordinates, missing files, wrong image
-- sizes and types.
return function(L, root)
  local c = L.category(root, "jacquard", "Jacquard and Cornell scenes through xgrasp scene")
  local W, H = 32, 32
  local function obj(u, v) return math.abs(u - 15.5) < 6 and math.abs(v - 15.5) < 4 end
  local rgb = L.png(W, H, 2, 8, function(u, v) return obj(u, v) and { 30, 160, 30 } or { 200, 200, 200 } end)
  local depth = L.tiff(W, H, "f32", function(u, v) return obj(u, v) and 0.95 or 1.0 end)
  local mask = L.png(W, H, 0, 8, function(u, v) return obj(u, v) and 255 or 0 end)
  local grasps = "15.5;15.5;0;14;4\n15.5;15.5;90;10;4\n"

  -- A Jacquard case: folder CASE/ with 0_a_RGB.png, 0_a_perfect_depth.tiff, 0_a_mask.png and
  -- 0_a_grasps.txt; o replaces (or, false, removes) some of them.
  local function jq(id, expect, needle, o)
    o = o or {}
    local files = { RGB = { "_RGB.png", rgb }, depth = { "_perfect_depth.tiff", depth }, mask = { "_mask.png", mask },
      grasps = { "_grasps.txt", grasps } }
    for key, f in pairs(files) do
      local bytes = o[key]
      if bytes == nil then bytes = f[2] end
      if bytes then c:file("jq-" .. id .. "/0_a" .. f[1], bytes) end
    end
    if o.extra then for name, bytes in pairs(o.extra) do c:file("jq-" .. id .. "/" .. name, bytes) end end
    local arg = o.folder and ("{d}/jq-" .. id) or ("{d}/jq-" .. id .. "/0_a")
    c:case("jq-" .. id, expect, expect == "refused" and needle or "-", "{x} scene --jacquard " .. arg .. " --out {o}")
  end

  jq("valid", "accepted")
  jq("valid-folder", "accepted", "-", { folder = true })
  jq("blank-lines-crlf", "accepted", "-", { grasps = "\r\n15.5;15.5;0;14;4\r\n\r\n" })
  jq("empty-grasps", "refused", "_grasps.txt", { grasps = "" })
  jq("grasps-four-fields", "refused", "_grasps.txt", { grasps = "15;15;0;14\n" })
  jq("grasps-six-fields", "refused", "_grasps.txt", { grasps = "15;15;0;14;4;9\n" })
  jq("grasps-words", "refused", "_grasps.txt", { grasps = "x;y;theta;w;h\n" })
  jq("grasps-nan", "refused", "_grasps.txt", { grasps = "nan;15;0;14;4\n" })
  jq("grasps-inf", "refused", "_grasps.txt", { grasps = "15;15;inf;14;4\n" })
  jq("grasps-negative-width", "refused", "_grasps.txt", { grasps = "15;15;0;-14;4\n" })
  jq("grasps-zero-jaw", "refused", "_grasps.txt", { grasps = "15;15;0;14;0\n" })
  jq("grasps-off-image", "refused", "_grasps.txt", { grasps = "15;15;0;14;4\n5000;-7000;0;14;4\n" })
  jq("grasps-off-image-negative", "refused", "_grasps.txt", { grasps = "-1;15;0;14;4\n" })
  jq("grasps-binary", "refused", "_grasps.txt", { grasps = L.random(3).bytes(500) })
  jq("grasps-huge-line", "refused", "_grasps.txt", { grasps = ("1"):rep(60000) .. ";1;1;1;1\n" })
  jq("missing-grasps", "refused", "0_a", { grasps = false })
  jq("missing-rgb", "refused", "_RGB.png", { RGB = false })
  jq("missing-depth", "refused", "_perfect_depth.tiff", { depth = false })
  jq("missing-mask", "refused", "_mask.png", { mask = false })
  jq("depth-size-mismatch", "refused", "_perfect_depth.tiff", { depth = L.tiff(16, 16, "f32", function() return 1 end) })
  jq("mask-size-mismatch", "refused", "_mask.png", { mask = L.png(16, 16, 0, 8, function() return 0 end) })
  jq("depth-u16", "refused", "_perfect_depth.tiff", { depth = L.tiff(W, H, "u16", function() return 1000 end) })
  jq("depth-all-nan", "refused", "_perfect_depth.tiff", { depth = L.tiff(W, H, "f32", function() return 0 / 0 end) })
  jq("depth-truncated", "refused", "_perfect_depth.tiff", { depth = depth:sub(1, 300) })
  jq("rgb-truncated", "refused", "_RGB.png", { RGB = rgb:sub(1, 100) })
  jq("rgb-random", "refused", "_RGB.png", { RGB = L.random(4).bytes(1000) })
  jq("mask-all-object", "refused", "_mask.png", { mask = L.png(W, H, 0, 8, function() return 255 end) })
  jq("mask-empty", "refused", "_mask.png", { mask = L.png(W, H, 0, 8, function() return 0 end) })
  jq("folder-two-scenes", "refused", "jq-folder-two-scenes", { folder = true, extra = { ["1_b_grasps.txt"] = grasps } })
  jq("folder-empty", "refused", "jq-folder-empty", { folder = true, grasps = false, RGB = false, depth = false, mask = false,
    extra = { ["readme.txt"] = "nothing here\n" } })

  -- Cornell: pcd0100.txt (x y z rgb index, mm), pcd0100r.png, pcd0100cpos.txt.
  local CW, CH, f = 20, 15, 25
  local function pcd(o)
    o = o or {}
    local t = { "# .PCD v.7 - Point Cloud Data file format", "FIELDS " .. (o.fields or "x y z rgb index"),
      "SIZE 4 4 4 4 4", "TYPE F F F F U", "COUNT " .. (o.count or "1 1 1 1 1"), "WIDTH " .. (o.width or 1),
      "HEIGHT 1", "POINTS " .. (o.points or CW * CH), "DATA " .. (o.data or "ascii") }
    local n = 0
    for v = 0, CH - 1 do
      for u = 0, CW - 1 do
        local z = (math.abs(u - 9.5) < 4 and math.abs(v - 7) < 3) and 550 or 600
        local x, y = (u - 9.5) * z / f, (v - 7) * z / f
        local idx = v * CW + u
        n = n + 1
        if o.line and o.line[n] then
          t[#t + 1] = o.line[n]
        elseif not (o.stop and n > o.stop) then
          t[#t + 1] = ("%.3f %.3f %.3f 4.2108e+06 %d"):format(x, y, z, o.index and o.index(idx) or idx)
        end
      end
    end
    return table.concat(t, "\n") .. "\n"
  end
  local crgb = L.png(CW, CH, 2, 8, function(u, v) return { 100 + u, 100 + v, 50 } end)
  local rect = "6 5\n14 5\n14 9\n6 9\n"
  local function cn(id, expect, needle, o)
    o = o or {}
    local d = "cn-" .. id .. "/"
    if o.pcd ~= false then c:file(d .. "pcd0100.txt", o.pcd or pcd()) end
    if o.png ~= false then c:file(d .. "pcd0100r.png", o.png or crgb) end
    if o.cpos ~= false then c:file(d .. "pcd0100cpos.txt", o.cpos or rect) end
    if o.cneg then c:file(d .. "pcd0100cneg.txt", o.cneg) end
    c:case("cn-" .. id, expect, expect == "refused" and needle or "-", "{x} scene --cornell {d}/" .. d .. (o.arg or "pcd0100.txt") .. " --out {o}")
  end
  cn("valid", "accepted")
  cn("valid-negatives", "accepted", "-", { cneg = "7 6\n13 6\n13 8\n7 8\n" })
  cn("nan-rectangle-skipped", "accepted", "-", { cpos = rect .. "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n" })
  cn("cpos-not-four", "refused", "cpos.txt", { cpos = "6 5\n14 5\n14 9\n" })
  cn("cpos-words", "refused", "cpos.txt", { cpos = "six five\n14 5\n14 9\n6 9\n" })
  cn("cpos-three-numbers", "refused", "cpos.txt", { cpos = "6 5 5\n14 5\n14 9\n6 9\n" })
  cn("cpos-empty", "refused", "cpos.txt", { cpos = "" })
  cn("cpos-off-image", "refused", "cpos.txt", { cpos = "1000 1000\n1022 1000\n1022 1014\n1000 1014\n" })
  cn("cpos-missing", "refused", "cpos.txt", { cpos = false })
  cn("png-missing", "refused", "r.png", { png = false })
  cn("png-truncated", "refused", "r.png", { png = crgb:sub(1, 90) })
  cn("pcd-index-out-of-range", "refused", "pcd0100.txt", { pcd = pcd({ index = function(i) return i == 5 and 999999 or i end }) })
  cn("pcd-index-negative", "refused", "pcd0100.txt", { pcd = pcd({ index = function(i) return i == 5 and -3 or i end }) })
  cn("pcd-index-fraction", "refused", "pcd0100.txt", { pcd = pcd({ line = { [7] = "1 2 600 4.2e6 6.5" } }) })
  cn("pcd-truncated", "refused", "pcd0100.txt", { pcd = pcd({ stop = 200 }) })
  cn("pcd-points-huge", "refused", "pcd0100.txt", { pcd = pcd({ points = "999999999999999" }) })
  cn("pcd-no-index-field", "refused", "pcd0100.txt", { pcd = pcd({ fields = "x y z rgb" , count = "1 1 1 1" }) })
  cn("pcd-binary", "refused", "pcd0100.txt", { pcd = pcd({ data = "binary" }) })
  cn("pcd-count-huge", "refused", "pcd0100.txt", { pcd = pcd({ count = "1 1 1 1 100000000" }) })
  cn("pcd-words", "refused", "pcd0100.txt", { pcd = pcd({ line = { [9] = "a b c d e" } }) })
  cn("pcd-all-nan", "refused", "pcd0100.txt", { pcd = (function()
    local t = { "FIELDS x y z rgb index", "COUNT 1 1 1 1 1", "POINTS 3", "DATA ascii" }
    for k = 0, 2 do t[#t + 1] = "nan nan nan 0 " .. k end
    return table.concat(t, "\n") .. "\n"
  end)() })
  cn("pcd-empty", "refused", "pcd0100.txt", { pcd = "" })
  cn("pcd-random", "refused", "pcd0100.txt", { pcd = L.random(8).bytes(800) })
  cn("not-txt", "refused", "pcd0100.pcd", { arg = "pcd0100.pcd" })
  cn("pcd-missing", "refused", "pcd0100.txt", { pcd = false })
  return c
end
