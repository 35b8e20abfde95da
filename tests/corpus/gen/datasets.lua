-- Dataset and scene folders for `xgrasp dataset --inspect`, `xgrasp train` and
-- `xgrasp predict --scene`: dataset.json values out of range, label files with bad checksums or
-- (with good checksums) points off the image, byte-flipped height images. A two-scene dataset
-- made by xgrasp itself is the base (base/); each case folder holds only the files it changes and
-- is copied over the base at run time.
return function(L, root)
  local c = L.category(root, "datasets", "dataset and scene folders through dataset --inspect, train, predict --scene")
  local base = c.dir .. "/base"
  L.sh(L.q(L.xgrasp) .. " dataset --out " .. L.q(base) .. " --scenes 2 --grippers 2f-v1 --no-camera --seed 3 > /dev/null 2>&1")
  local s0 = "scenes/scene-000000/"
  local dataset_json = L.read(base .. "/dataset.json")
  local manifest0 = L.read(base .. "/" .. s0 .. "manifest.json")
  local labels0 = L.read(base .. "/" .. s0 .. "labels-2f-v1.xgl")
  local height0 = L.read(base .. "/" .. s0 .. "height.tiff")
  local scene_json0 = L.read(base .. "/" .. s0 .. "scene.json")

  local function sub(text, key, value)
    local out, n = text:gsub('\n(%s*)"' .. key .. '": [^\n]*', function(indent)
      if value == false then return "" end
      return "\n" .. indent .. '"' .. key .. '": ' .. value .. ","
    end, 1)
    assert(n == 1, key)
    return (out:gsub(",(%s*})", "%1"))
  end
  -- The scene-000000 manifest with one file's size and checksum replaced.
  local function manifest_for(name, bytes)
    local out, n = manifest0:gsub('("bytes": )%d+(,%s*"fnv1a64": ")%x+(",%s*"name": "' .. name:gsub("%p", "%%%0") .. '")',
      function(a, b, d) return a .. #bytes .. b .. ("%016x"):format(L.fnv1a64(bytes)) .. d end, 1)
    assert(n == 1, name)
    return out
  end
  -- A label file re-packed: fields of the header and per-point records, checksum recomputed.
  local function labels(o)
    o = o or {}
    local magic, version, P, fingers, reserved, res, hash, len, pos = string.unpack("<c8I4I4I4I4dI8I4", labels0)
    local name = labels0:sub(pos, pos + len - 1)
    pos = pos + len
    -- The first 60 points only (a shorter file, still valid).
    P = math.min(P, 60)
    local points = {}
    for k = 1, P do
      points[k] = { string.unpack("<i2i2I2I2", labels0, pos + (k - 1) * 8) }
    end
    local P0 = string.unpack("<I4", labels0, 13)
    local bits = labels0:sub(pos + P0 * 8, pos + P0 * 8 + P * 112 - 1)
    if o.point then o.point(points) end
    local head = string.pack("<c8I4I4I4I4dI8I4", o.magic or magic, o.version or version, o.P or P, o.fingers or fingers,
      reserved, o.res or res, o.hash or hash, #(o.name or name)) .. (o.name or name)
    local t = { head }
    for _, p in ipairs(points) do t[#t + 1] = string.pack("<i2i2I2I2", p[1], p[2], p[3], p[4]) end
    local all = table.concat(t) .. bits
    return all .. string.pack("<I8", L.fnv1a64(all))
  end

  local inspect = "{x} dataset --inspect {w}/ds"
  local train = "{x} train --data {w}/ds --out {o}/m --epochs 1 --threads 1"
  local function ds(id, expect, needle, files, cmd)
    for name, bytes in pairs(files) do c:file(id .. "/" .. name, bytes) end
    if not next(files) then c:file(id .. "/.keep", "") end
    c:case(id, expect, expect == "refused" and needle or "-",
      "rm -rf {w}/ds && cp -r {d}/base {w}/ds && cp -r {d}/" .. id .. "/. {w}/ds/ && rm -f {w}/ds/.keep && " .. (cmd or inspect))
  end
  -- A label-file case: the file and its manifest entry both updated (the checksums agree).
  local function label_case(id, needle, bytes, cmd)
    ds(id, "refused", needle, { [s0 .. "labels-2f-v1.xgl"] = bytes, [s0 .. "manifest.json"] = manifest_for("labels-2f-v1.xgl", bytes) }, cmd)
  end

  -- Valid (accepted).
  ds("inspect-valid", "accepted", nil, {})
  ds("train-valid", "accepted", nil, {}, train)
  ds("inspect-max-scenes", "accepted", nil, {}, inspect .. " --max-scenes 1")

  -- dataset.json.
  local function dj(id, needle, key, value, cmd) ds(id, "refused", needle or key, { ["dataset.json"] = sub(dataset_json, key, value) }, cmd) end
  dj("scenes-int-max", nil, "scenes", "2147483647")
  dj("scenes-negative", nil, "scenes", "-1")
  dj("scenes-zero", nil, "scenes", "0")
  dj("scenes-fraction", nil, "scenes", "2.5")
  dj("scenes-string", nil, "scenes", '"2"')
  dj("resolution-zero", nil, "mm_per_px", "0")
  dj("resolution-null", "dataset.json", "mm_per_px", "null")
  dj("resolution-zero-train", nil, "mm_per_px", "0", train)
  dj("cols-zero", nil, "cols", "0")
  dj("rows-mismatch", nil, "rows", "100")
  dj("grippers-empty", nil, "grippers", "[]")
  dj("grippers-empty-train", nil, "grippers", "[]", train)
  dj("format-wrong", nil, "format", '"xgrasp-datasett"')
  dj("version-two", nil, "version", "2")
  dj("split-unknown", nil, "split", '"banana"')
  dj("stride-zero", nil, "point_stride_px", "0")
  dj("margin-negative", nil, "point_margin_px", "-1")
  ds("gripper-name-path", "refused", "name", { ["dataset.json"] = (dataset_json:gsub('"name": "2f%-v1"', '"name": "../../../outside/pwned"', 1)) })
  ds("gripper-name-unknown", "refused", "nosuch", { ["dataset.json"] = (dataset_json:gsub('"name": "2f%-v1"', '"name": "nosuch"', 1)) }, train)
  ds("gripper-fingers-zero", "refused", "fingers", { ["dataset.json"] = (dataset_json:gsub('"fingers": 2', '"fingers": 0', 1)) })
  ds("dataset-json-empty", "refused", "dataset.json", { ["dataset.json"] = "" })
  ds("dataset-json-truncated", "refused", "dataset.json", { ["dataset.json"] = dataset_json:sub(1, 100) })
  ds("dataset-json-deep", "refused", "dataset.json", { ["dataset.json"] = ("["):rep(10000) .. ("]"):rep(10000) })
  c:case("dataset-json-missing", "refused", "dataset.json", "mkdir -p {w}/ds && {x} dataset --inspect {w}/ds")

  -- Manifests and checksums.
  ds("manifest-checksum-wrong", "refused", "labels-2f-v1.xgl", { [s0 .. "manifest.json"] = (manifest0:gsub('("fnv1a64": ")%x+(",%s*"name": "labels)', "%10000000000000000%2", 1)) })
  ds("manifest-garbage", "refused", "manifest.json", { [s0 .. "manifest.json"] = "{\"files\": 7}" })
  ds("manifest-truncated", "refused", "manifest.json", { [s0 .. "manifest.json"] = manifest0:sub(1, 50) })
  ds("manifest-names-outside", "refused", "not a plain file name", { [s0 .. "manifest.json"] = (manifest0:gsub('"name": "rgb.png"', '"name": "../../../../etc/passwd"', 1)) })
  ds("label-bit-flipped", "refused", "labels-2f-v1.xgl", { [s0 .. "labels-2f-v1.xgl"] = L.flip(labels0, 200, 0x01) })
  ds("label-bit-flipped-train", "refused", "labels-2f-v1.xgl", { [s0 .. "labels-2f-v1.xgl"] = L.flip(labels0, 200, 0x01) }, train)

  -- Label files whose checksums agree with their damage.
  label_case("label-magic", "labels-2f-v1.xgl", labels({ magic = "XGLABEL9" }))
  label_case("label-version", "labels-2f-v1.xgl", labels({ version = 7 }))
  label_case("label-count-huge", "labels-2f-v1.xgl", labels({ P = 0x7FFFFFFF }))
  label_case("label-count-huge-train", "labels-2f-v1.xgl", labels({ P = 0x7FFFFFFF }), train)
  label_case("label-truncated", "labels-2f-v1.xgl", labels():sub(1, 3000))
  label_case("label-off-image", "labels-2f-v1.xgl", labels({ point = function(p) p[1][1], p[1][2] = 5000, -7000 end }))
  label_case("label-off-image-train", "labels-2f-v1.xgl", labels({ point = function(p) p[3][1], p[3][2] = 224, 224 end }), train)
  label_case("label-negative-train", "labels-2f-v1.xgl", labels({ point = function(p) p[2][1] = -1 end }), train)
  label_case("label-target-unknown-train", "labels-2f-v1.xgl", labels({ point = function(p) p[1][3] = 99 end }), train)
  label_case("label-resolution-mismatch", "labels-2f-v1.xgl", labels({ res = 1.0 }))
  label_case("label-fingers-mismatch", "labels-2f-v1.xgl", labels({ fingers = 5 }))
  label_case("label-gripper-mismatch", "labels-2f-v1.xgl", labels({ name = "3f-v1" }))
  -- Points off the scene (checksums valid) reach the sample sheet's drawing only through the
  -- scene check; a NaN resolution matches no scene.
  local sheet = "{x} dataset --inspect {w}/ds --sheet {o}/sheet.png"
  label_case("label-far-sheet", "labels-2f-v1.xgl", labels({ point = function(p) p[1][1], p[1][2] = 32767, 32767 end }), sheet)
  label_case("label-negative-sheet", "labels-2f-v1.xgl", labels({ point = function(p) p[2][1], p[2][2] = -5, -32768 end }), sheet)
  label_case("label-resolution-nan", "labels-2f-v1.xgl", labels({ res = 0 / 0 }))
  label_case("label-resolution-nan-train", "labels-2f-v1.xgl", labels({ res = 0 / 0 }), train)
  -- Ground truth that disagrees with itself (manifests updated): a label in objects.png that
  -- scene.json does not list, and an object in scene.json that no pixel has.
  local unlisted = L.png(224, 224, 0, 16, function(u, v) return (u >= 100 and u < 110 and v >= 100 and v < 110) and 60000 or 0 end)
  local ghost, n = scene_json0:gsub('\n    }\n  %],', '\n    },\n    {\n      "complex": false,\n      "family": "sphere",\n      "label": 99,\n      "seed": 1\n    }\n  ],', 1)
  assert(n == 1, "scene.json objects")
  for _, cmd in ipairs({ { "", inspect }, { "-train", train } }) do
    ds("objects-label-unlisted" .. cmd[1], "refused", "label 60000",
      { [s0 .. "objects.png"] = unlisted, [s0 .. "manifest.json"] = manifest_for("objects.png", unlisted) }, cmd[2])
    ds("scene-json-ghost-object" .. cmd[1], "refused", "label 99",
      { [s0 .. "scene.json"] = ghost, [s0 .. "manifest.json"] = manifest_for("scene.json", ghost) }, cmd[2])
  end

  -- Height images (manifest updated): NaN heights, a byte-flipped strip.
  -- The float pixels start at byte 8 (one strip): NaN over rows 22 to 44, then exponents flipped.
  local nan_height = height0:sub(1, 20000) .. ("\xFF"):rep(20000) .. height0:sub(40001)
  c:file("shared/height-nan.tiff", nan_height)
  ds("height-nan-train", "refused", "height at pixel", { [s0 .. "manifest.json"] = manifest_for("height.tiff", nan_height) },
    "cp {d}/shared/height-nan.tiff {w}/ds/" .. s0 .. "height.tiff && " .. train)
  local flipped = height0
  for k = 0, 400 do flipped = L.flip(flipped, 20000 + 4 * k + 4, 0x7F) end  -- 1-based: byte 3, the exponent
  c:file("shared/height-flipped.tiff", flipped)
  ds("height-flipped-train", "refused", "height at pixel", { [s0 .. "manifest.json"] = manifest_for("height.tiff", flipped) },
    "cp {d}/shared/height-flipped.tiff {w}/ds/" .. s0 .. "height.tiff && " .. train)

  -- Scene folders for predict --scene (a copy of scene-000000 with the case's files).
  local function sc(id, expect, needle, files, extra)
    for name, bytes in pairs(files) do c:file(id .. "/" .. name, bytes) end
    c:case(id, expect, expect == "refused" and needle or "-",
      "rm -rf {w}/s && cp -r {d}/base/" .. s0 .. " {w}/s && cp -r {d}/" .. id .. "/. {w}/s/ && " .. (extra or "") ..
      "{x} predict --scene {w}/s --gripper 2f-v1 --out {o}")
  end
  sc("scene-valid", "accepted", nil, { ["notes.txt"] = "a file the scene reader ignores\n" })
  sc("scene-json-garbage", "refused", "scene.json", { ["scene.json"] = "not json" })
  sc("scene-json-resolution-zero", "refused", "resolution 0", { ["scene.json"] = sub(scene_json0, "mm_per_px", "0") })
  sc("scene-json-width-huge", "refused", "scene.json", { ["scene.json"] = sub(scene_json0, "width_px", "1000000000") })
  sc("scene-height-truncated", "refused", "height.tiff", { ["height.tiff"] = height0:sub(1, 5000) })
  sc("scene-height-nan", "refused", "height at pixel", { [".keep"] = "" }, "cp {d}/shared/height-nan.tiff {w}/s/height.tiff && ")
  sc("scene-height-small", "refused", "height must be", { ["height.tiff"] = L.tiff(100, 100, "f32", function() return 0 end) })
  sc("scene-rgb-small", "refused", "rgb.png", { ["rgb.png"] = L.png(10, 10, 2, 8, function() return { 0, 0, 0 } end) })
  sc("scene-valid-missing", "refused", "valid.png", { [".keep"] = "" }, "rm {w}/s/valid.png && ")
  return c
end
