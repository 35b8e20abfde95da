-- RGB-D images and camera intrinsics for `xgrasp scene --rgb --depth --camera`: a 64 x 48 view
-- of a table at 0.6 m with a box, as 16-bit PNG and float TIFF depth, then wrong sizes and bit
-- depths, truncated and corrupt images, and intrinsics JSON with missing, wrong or huge fields.
return function(L, root)
  local c = L.category(root, "rgbd", "RGB-D images and intrinsics through xgrasp scene --depth --camera")
  local W, H = 64, 48
  local function box(u, v) return math.abs(u - 31.5) < 8 and math.abs(v - 23.5) < 6 end
  local function depth_mm(u, v) return box(u, v) and 550 or 600 end
  local function colour(u, v) return box(u, v) and { 200, 40, 40 } or { 120, 120, 120 } end
  local png16 = L.png(W, H, 0, 16, depth_mm)
  local tiff = L.tiff(W, H, "f32", function(u, v) return depth_mm(u, v) / 1000 end)
  local rgb = L.png(W, H, 2, 8, colour)
  c:file("depth.png", png16)
  c:file("depth.tiff", tiff)
  c:file("rgb.png", rgb)

  local function camera(fields, raw)
    if raw then return raw end
    local base = { fx = "60", fy = "60", cx = "31.5", cy = "23.5", width = "64", height = "48", depth_scale = "0.001" }
    local order = { "fx", "fy", "cx", "cy", "width", "height", "depth_scale", "world_from_camera", "note" }
    for k, v in pairs(fields or {}) do base[k] = v end
    local t = {}
    for _, k in ipairs(order) do
      if base[k] ~= nil and base[k] ~= false then t[#t + 1] = ('"%s": %s'):format(k, base[k]) end
    end
    return "{" .. table.concat(t, ", ") .. "}\n"
  end
  c:file("camera.json", camera())
  c:file("camera-tiff.json", camera({ depth_scale = "1" }))
  local down = "[1, 0, 0, 0,  0, -1, 0, 0,  0, 0, -1, 0.6,  0, 0, 0, 1]"

  local function run(id, expect, needle, rgb_file, depth_file, camera_file)
    local r = rgb_file and (" --rgb {d}/" .. rgb_file) or ""
    c:case(id, expect, expect == "refused" and needle or "-",
      "{x} scene" .. r .. " --depth {d}/" .. depth_file .. " --camera {d}/" .. camera_file .. " --out {o}")
  end
  -- A case with its own camera JSON.
  local function cam(id, expect, needle, fields, raw)
    local file = "camera-" .. id .. ".json"
    c:file(file, camera(fields, raw))
    run(id, expect, needle == "FILE" and file or needle, "rgb.png", "depth.png", file)
  end
  -- A case with its own depth image (16-bit PNG camera unless the file is a TIFF).
  local function depth(id, expect, file, bytes)
    c:file(file, bytes)
    run(id, expect, file, "rgb.png", file, file:match("%.tiff?$") and "camera-tiff.json" or "camera.json")
  end
  local function colour_case(id, expect, file, bytes)
    c:file(file, bytes)
    run(id, expect, file, file, "depth.png", "camera.json")
  end

  -- Valid inputs (accepted).
  run("png16-depth", "accepted", "-", "rgb.png", "depth.png", "camera.json")
  run("tiff-depth", "accepted", "-", "rgb.png", "depth.tiff", "camera-tiff.json")
  run("depth-only", "accepted", "-", nil, "depth.png", "camera.json")
  cam("world-from-camera", "accepted", "-", { world_from_camera = down })
  cam("extra-field", "accepted", "-", { note = '"a field xgrasp does not know"' })
  depth("some-missing-depth", "accepted", "holes.png", L.png(W, H, 0, 16, function(u, v) return (u + v) % 7 == 0 and 0 or depth_mm(u, v) end))
  colour_case("rgb-16-bit", "accepted", "rgb16.png", L.png(W, H, 2, 16, function(u, v)
    local p = colour(u, v)
    return { p[1] * 257, p[2] * 257, p[3] * 257 }
  end))
  colour_case("rgb-grey", "accepted", "grey.png", L.png(W, H, 0, 8, function(u, v) return box(u, v) and 200 or 100 end))
  c:case("predict-rgbd", "accepted:3", "-", "{x} predict --rgb {d}/rgb.png --depth {d}/depth.png --intrinsics {d}/camera.json --gripper 2f-v1 --out {o}")

  -- Intrinsics.
  for _, k in ipairs({ "fx", "fy", "cx", "cy", "width", "height" }) do
    cam("missing-" .. k, "refused", k, { [k] = false })
  end
  cam("fx-zero", "refused", "fx", { fx = "0" })
  cam("fx-negative", "refused", "fx", { fx = "-60" })
  cam("fx-huge", "refused", "fx", { fx = "1e300" })
  cam("fx-overflow", "refused", "FILE", { fx = "1e999" })
  cam("fx-string", "refused", "fx", { fx = '"sixty"' })
  cam("fx-nan-literal", "refused", "FILE", { fx = "NaN" })
  cam("cx-outside", "refused", "cx", { cx = "-5000" })
  cam("width-mismatch", "refused", "depth.png", { width = "640" })
  cam("height-zero", "refused", "height", { height = "0" })
  cam("width-negative", "refused", "width", { width = "-64" })
  cam("width-huge", "refused", "width", { width = "1000000000000" })
  cam("depth-scale-zero", "refused", "depth_scale", { depth_scale = "0" })
  cam("depth-scale-negative", "refused", "depth_scale", { depth_scale = "-0.001" })
  cam("wfc-short", "refused", "world_from_camera", { world_from_camera = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0]" })
  cam("wfc-null-entry", "refused", "world_from_camera", { world_from_camera = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, null, 0, 0, 0, 1]" })
  cam("wfc-not-rotation", "refused", "world_from_camera", { world_from_camera = "[2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]" })
  cam("wfc-last-row", "refused", "world_from_camera", { world_from_camera = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]" })
  cam("top-level-array", "refused", "FILE", nil, "[60, 60, 31.5, 23.5]\n")
  cam("empty-json", "refused", "FILE", nil, "")
  cam("truncated-json", "refused", "FILE", nil, camera():sub(1, 40))
  cam("deep-json", "refused", "FILE", nil, ("["):rep(20000) .. ("]"):rep(20000))
  run("camera-missing", "refused", "gone.json", "rgb.png", "depth.png", "gone.json")

  -- Depth images.
  depth("depth-8-bit", "refused", "depth8.png", L.png(W, H, 0, 8, function(u, v) return depth_mm(u, v) // 4 end))
  depth("depth-rgb", "refused", "depth-rgb.png", rgb)
  depth("depth-truncated", "refused", "depth-truncated.png", png16:sub(1, #png16 // 2))
  depth("depth-bad-crc", "refused", "depth-crc.png", L.flip(png16, 30, 0x01))
  depth("depth-bomb-header", "refused", "depth-bomb.png", L.set(png16, 17, string.pack(">I4I4", 100000, 100000)))
  depth("depth-zero-width", "refused", "depth-zero-width.png", L.set(png16, 17, string.pack(">I4", 0)))
  depth("depth-all-zero", "refused", "depth-zero.png", L.png(W, H, 0, 16, function() return 0 end))
  depth("depth-random", "refused", "depth-random.png", L.random(5).bytes(3000))
  depth("tiff-all-nan", "refused", "nan.tiff", L.tiff(W, H, "f32", function() return 0 / 0 end))
  depth("tiff-negative", "refused", "negative.tiff", L.tiff(W, H, "f32", function() return -0.6 end))
  depth("tiff-truncated", "refused", "truncated.tiff", tiff:sub(1, #tiff // 2))
  depth("tiff-strip-offset", "refused", "strip-offset.tiff", L.set(tiff, 5, string.pack("<I4", 0x7FFFFFF0)))
  depth("tiff-u8", "refused", "u8.tiff", L.tiff(W, H, "u8", function() return 150 end))
  depth("tiff-size-mismatch", "refused", "small.tiff", L.tiff(32, 24, "f32", function() return 0.6 end))

  -- Colour images.
  colour_case("rgb-wrong-size", "refused", "rgb-small.png", L.png(32, 24, 2, 8, function() return { 1, 2, 3 } end))
  colour_case("rgb-truncated", "refused", "rgb-truncated.png", rgb:sub(1, 200))
  colour_case("rgb-random", "refused", "rgb-random.png", L.random(9).bytes(2000))
  run("rgb-missing", "refused", "gone.png", "gone.png", "depth.png", "camera.json")
  return c
end
