-- JSON inputs: grasp files for `xgrasp sim --grasp` (deep nesting, huge numbers, wrong types,
-- values off the scene, names used as paths) on a synthetic scene of the dataset base.
return function(L, root)
  local c = L.category(root, "json", "grasp JSON through xgrasp sim --grasp")
  local scene = "{d}/../datasets/base/scenes/scene-000000"
  local fields = {
    { "gripper", '"2f-v1"' }, { "mm_per_px", "1.5" }, { "point_px", "[108, 90]" }, { "angle_deg", "90.0" },
    { "angle_index", "18" }, { "width_mm", "70.0" }, { "width_index", "11" },
  }
  local function grasp(o, extra)
    o = o or {}
    local t = {}
    for _, kv in ipairs(fields) do
      local v = o[kv[1]]
      if v == nil then v = kv[2] end
      if v then t[#t + 1] = ('"%s": %s'):format(kv[1], v) end
    end
    return "{" .. table.concat(t, ", ") .. (extra or "") .. "}\n"
  end
  local function case(id, expect, needle, text, opts)
    local file = id .. ".json"
    c:file(file, text)
    c:case(id, expect, expect == "refused" and (needle or file) or "-",
      "mkdir -p {o} && {x} sim --scene " .. scene .. " --grasp {d}/" .. file .. (opts or "") .. " --out {o}/sim.json")
  end

  -- Valid (accepted).
  case("valid", "accepted", nil, grasp())
  case("valid-extra-fields", "accepted", nil, grasp(nil, ', "notes": "x", "candidates": [{"a": [1, 2, {"b": null}]}]'))
  case("valid-unicode-escapes", "accepted", nil, grasp(nil, ', "notes": "\\u00e9\\ud83d\\ude00\\n\\t"'))
  case("valid-nested-60", "accepted", nil, grasp(nil, ', "deep": ' .. ("["):rep(60) .. ("]"):rep(60)))
  case("valid-whitespace", "accepted", nil, "\n\n  \t" .. grasp():gsub(", ", " ,\r\n   ") .. "\n\n")
  case("valid-gripper-flag", "accepted", nil, grasp({ gripper = false }), " --gripper 2f-v1")

  -- Not a JSON object.
  case("empty", "refused", nil, "")
  case("not-json", "refused", nil, "point 108 90, angle 90\n")
  case("truncated", "refused", nil, grasp():sub(1, 50))
  case("top-level-array", "refused", nil, "[108, 90, 90, 70]\n")
  case("top-level-string", "refused", nil, '"2f-v1"\n')
  case("top-level-number", "refused", nil, "42\n")
  case("top-level-null", "refused", nil, "null\n")
  case("trailing-garbage", "refused", nil, grasp() .. "} ]]\n")
  case("trailing-comma", "refused", nil, grasp(nil, ","))
  case("comments", "refused", nil, "// a grasp\n" .. grasp())
  case("single-quotes", "refused", nil, (grasp():gsub('"', "'")))
  case("nan-literal", "refused", nil, grasp({ angle_deg = "NaN" }))
  case("infinity-literal", "refused", nil, grasp({ width_mm = "Infinity" }))
  case("unterminated-string", "refused", nil, '{"gripper": "2f-v1, "point_px": [108, 90]}\n')
  case("control-char-in-string", "refused", nil, grasp({ gripper = '"2f\1v1"' }))
  case("invalid-utf8", "refused", nil, grasp({ gripper = '"2f-v1\xff\xfe"' }))
  case("lone-surrogate", "refused", nil, grasp({ gripper = '"\\ud800"' }))

  -- Depth.
  case("deep-array-65", "refused", nil, grasp(nil, ', "deep": ' .. ("["):rep(65) .. ("]"):rep(65)))
  case("deep-array-20k", "refused", nil, ("["):rep(20000) .. ("]"):rep(20000))
  case("deep-object-10k", "refused", nil, ('{"a":'):rep(10000) .. "1" .. ("}"):rep(10000))
  case("deep-unclosed", "refused", nil, ("["):rep(20000))

  -- Numbers.
  case("number-overflow", "refused", nil, grasp({ width_mm = "1e999" }))
  case("number-negative-overflow", "refused", nil, grasp({ angle_deg = "-1e999", angle_index = false }))
  case("number-long-digits", "refused", nil, grasp({ width_mm = ("9"):rep(5000) }))
  case("point-huge", "refused", "grasp point", grasp({ point_px = "[1e300, 1e300]" }))
  case("point-off-scene", "refused", "grasp point", grasp({ point_px = "[5000, 5000]" }))
  case("point-negative", "refused", "grasp point", grasp({ point_px = "[-3, 90]" }))
  case("point-three-numbers", "refused", "point_px", grasp({ point_px = "[108, 90, 1]" }))
  case("point-strings", "refused", "point_px", grasp({ point_px = '["108", "90"]' }))
  case("point-null", "refused", "point_px", grasp({ point_px = "null" }))
  case("point-object", "refused", "point_px", grasp({ point_px = '{"u": 108, "v": 90}' }))
  case("point-missing", "refused", "point_px", grasp({ point_px = false }))
  case("angle-index-72", "refused", "angle_index", grasp({ angle_index = "72", angle_deg = false }))
  case("angle-index-negative", "refused", "angle_index", grasp({ angle_index = "-1", angle_deg = false }))
  case("angle-index-fraction", "refused", "angle_index", grasp({ angle_index = "1.5", angle_deg = false }))
  case("angle-string", "refused", "angle", grasp({ angle_deg = '"ninety"', angle_index = false }))
  case("angle-missing", "refused", "angle", grasp({ angle_deg = false, angle_index = false }))
  case("width-negative", "refused", "grasp width", grasp({ width_mm = "-5", width_index = false }))
  case("width-huge", "refused", "grasp width", grasp({ width_mm = "1e9", width_index = false }))
  case("width-missing", "refused", "width", grasp({ width_mm = false, width_index = false }))
  case("resolution-zero", "refused", "mm_per_px", grasp({ mm_per_px = "0" }))
  case("resolution-mismatch", "refused", "mm_per_px", grasp({ mm_per_px = "2.0" }))
  case("resolution-string", "refused", "mm_per_px", grasp({ mm_per_px = '"fine"' }))

  -- The gripper named in the file.
  case("gripper-unknown", "refused", "nosuch", grasp({ gripper = '"nosuch"' }))
  case("gripper-number", "refused", "gripper", grasp({ gripper = "7" }))
  case("gripper-missing", "refused", "gripper", grasp({ gripper = false }))
  case("gripper-path-outside", "refused", "passwd", grasp({ gripper = '"../../../../../../../../etc/passwd"' }))
  case("gripper-absolute-path", "refused", "passwd", grasp({ gripper = '"/etc/passwd"' }))
  case("gripper-huge-name", "refused", "gripper", grasp({ gripper = '"' .. ("g"):rep(20000) .. '"' }))
  return c
end
