-- Model folders for `xgrasp predict --model DIR` (scene network, and the GPP + AWP with
-- --method awp): model.json garbage, nulls, wrong shapes and values, weights that are missing,
-- truncated, random or of another network. Each case folder holds the model.json; the shipped
-- weights are copied beside it at run time unless the case has its own weights.pt.
return function(L, root)
  local c = L.category(root, "models", "model folders through xgrasp predict --model")
  local home = L.home
  local scene_json = L.read(home .. "/assets/models/scene/model.json")
  local awp_json = L.read(home .. "/assets/models/default/model.json")
  local scene_weights = L.read(home .. "/assets/models/scene/weights.pt")
  local grc_weights = L.read(home .. "/assets/models/grconvnet/weights.pt")


  local function sub(text, key, value)
    local out, n = text:gsub('"' .. key .. '": [^\n]*\n', function(line)
      local comma = line:match(",%s*$") and "," or ""
      if value == false then return "" end
      return '"' .. key .. '": ' .. value .. comma .. "\n"
    end, 1)
    assert(n == 1, key)
    return out
  end
  local function weights_block(text, bytes, hash, file)
    text = text:gsub('"bytes": %d+', '"bytes": ' .. bytes, 1)
    text = text:gsub('"fnv1a64": "%x+"', '"fnv1a64": "' .. hash .. '"', 1)
    if file then text = text:gsub('"file": "weights.pt"', '"file": "' .. file .. '"', 1) end
    return text
  end
  local hex = function(s) return ("%016x"):format(L.fnv1a64(s)) end

  local function model(id, expect, needle, json, o)
    o = o or {}
    local method = o.awp and " --method awp" or ""
    local shipped = o.awp and "default" or "scene"
    if json then c:file(id .. "/model.json", json) else c:file(id .. "/.keep", "") end
    if o.weights then c:file(id .. "/weights.pt", o.weights) end
    if o.weights_dir then c:file(id .. "/weights.pt/.keep", "") end
    local setup = "rm -rf {w}/m && cp -r {d}/" .. id .. " {w}/m && "
    if not o.no_weights then
      setup = setup .. "{ [ -e {w}/m/weights.pt ] || cp " .. (o.weights_from or ("{r}/assets/models/" .. shipped .. "/weights.pt")) .. " {w}/m/; } && "
    end
    c:case(id, expect, expect == "refused" and needle or "-",
      setup .. "{x} predict --scene {d}/../datasets/base/scenes/scene-000000 --gripper 2f-v1" .. method .. " --model {w}/m --out {o}")
  end

  -- Valid (accepted).
  model("scene-valid", "accepted", nil, scene_json)
  model("scene-extra-field", "accepted", nil, sub(scene_json, "notes", '"unknown fields are ignored", "extra": [1, 2, {"a": null}]'))
  model("scene-notes-unicode", "accepted", nil, sub(scene_json, "notes", '"\\u00e9\\u4e2d\\ud83d\\ude00 notes"'))

  -- model.json that is not a model description.
  model("empty-json", "refused", "model.json", "")
  model("not-json", "refused", "model.json", "weights, probably\n")
  model("truncated-json", "refused", "model.json", scene_json:sub(1, 120))
  model("top-level-array", "refused", "model.json", "[1, 2, 3]\n")
  model("top-level-null", "refused", "model.json", "null\n")
  model("deep-json", "refused", "model.json", ('{"a":'):rep(5000) .. "1" .. ("}"):rep(5000))
  model("no-model-json", "refused", "model.json", nil)
  model("format-wrong", "refused", "format", sub(scene_json, "format", '"xgrasp-modle"'))
  model("format-missing", "refused", "format", sub(scene_json, "format", false))
  model("kind-unknown", "refused", "kind", sub(scene_json, "kind", '"transformer"'))
  model("kind-null", "refused", "kind", sub(scene_json, "kind", "null"))
  model("kind-number", "refused", "kind", sub(scene_json, "kind", "7"))
  model("version-two", "refused", "version", sub(scene_json, "version", "2"))
  model("version-string", "refused", "version", sub(scene_json, "version", '"1"'))
  model("resolution-zero", "refused", "model.json", sub(scene_json, "mm_per_px", "0"))
  model("resolution-null", "refused", "model.json", sub(scene_json, "mm_per_px", "null"))
  model("resolution-mismatch", "refused", "does not match", sub(scene_json, "mm_per_px", "1.0"))
  model("resolution-negative", "refused", "model.json", sub(scene_json, "mm_per_px", "-1.5"))
  model("resolution-huge", "refused", "resolution", sub(scene_json, "mm_per_px", "1e308"))
  model("scene-px-zero", "refused", "scene_px", sub(scene_json, "scene_px", "0"))
  model("scene-px-negative", "refused", "scene_px", sub(scene_json, "scene_px", "-224"))
  model("scene-px-huge", "refused", "scene_px must be a multiple of 32 in", sub(scene_json, "scene_px", "1000000000"))
  model("scene-px-fraction", "refused", "scene_px", sub(scene_json, "scene_px", "224.5"))
  model("scene-px-string", "refused", "model.json", sub(scene_json, "scene_px", '"224"'))
  model("camera-views-out-of-range", "refused", "camera_views", sub(scene_json, "camera_views", "7"))
  model("grippers-string", "refused", "model.json", (scene_json:gsub('"training_grippers": %b[]', '"training_grippers": "2f-v1"', 1)))
  model("grippers-numbers", "refused", "model.json", (scene_json:gsub('"training_grippers": %b[]', '"training_grippers": [1, 2]', 1)))
  model("weights-missing-block", "refused", "weights", (scene_json:gsub(',%s*"weights": %b{}', "", 1)))
  model("weights-null", "refused", "weights", (scene_json:gsub('"weights": %b{}', '"weights": null', 1)))
  model("weights-file-outside", "refused", "weights", weights_block(scene_json, #scene_weights, hex(scene_weights), "../../../../../../etc/passwd"))
  model("weights-file-dev-zero", "refused", "weights", weights_block(scene_json, #scene_weights, hex(scene_weights), "/dev/zero"))
  model("weights-bytes-wrong", "refused", "weights.pt", weights_block(scene_json, 12345, hex(scene_weights)))
  model("weights-bytes-negative", "refused", "bytes", weights_block(scene_json, -1, hex(scene_weights)))
  model("weights-bytes-huge", "refused", "bytes", weights_block(scene_json, "1000000000000000000", hex(scene_weights)))
  model("weights-checksum-wrong", "refused", "weights.pt", weights_block(scene_json, #scene_weights, "0123456789abcdef"))
  model("weights-checksum-not-hex", "refused", "model.json", (scene_json:gsub('"fnv1a64": "%x+"', '"fnv1a64": "not a hash"', 1)))
  model("weights-checksum-number", "refused", "model.json", (scene_json:gsub('"fnv1a64": "%x+"', '"fnv1a64": 42', 1)))

  -- Weights files (their checksums updated, so the loader itself meets them).
  local cut = scene_weights:sub(1, 4096)
  model("weights-truncated", "refused", "weights.pt", weights_block(scene_json, #cut, hex(cut)), { weights = cut })
  local junk = L.random(21).bytes(3000)
  model("weights-random", "refused", "weights.pt", weights_block(scene_json, #junk, hex(junk)), { weights = junk })
  model("weights-empty", "refused", "weights.pt", weights_block(scene_json, 0, hex("")), { weights = "" })
  model("weights-of-grconvnet", "refused", "weights.pt", weights_block(scene_json, #grc_weights, hex(grc_weights)),
    { weights_from = "{r}/assets/models/grconvnet/weights.pt" })
  model("weights-absent", "refused", "weights.pt", scene_json, { no_weights = true })
  model("weights-folder", "refused", "weights.pt", scene_json, { weights_dir = true })

  -- GPP + AWP model.json (--method awp).
  local function awp(id, needle, json) model("awp-" .. id, "refused", needle, json, { awp = true }) end
  awp("prototype-short", "prototype", (awp_json:gsub('"prototype": %[%s*[^,]+,', '"prototype": [', 1)))
  awp("prototype-null", "prototype", (awp_json:gsub('"prototype": %[%s*[^,]+,', '"prototype": [null,', 1)))
  awp("angles-71", "angles", sub(awp_json, "angles", "71"))
  awp("embedding-zero", "embedding", sub(awp_json, "embedding", "0"))
  awp("crop-huge", "model.json", sub(awp_json, "awp_crop_px", "1000000000"))
  awp("channels-unknown", "gripper_channels", sub(awp_json, "gripper_channels", '"none"'))
  -- The AWP's kind and the format disagree: weights of one kind must not load as another.
  awp("fusion-format-mismatch", "version 3 is the aligned AWP", sub(awp_json, "version", "2"))
  awp("fusion-unknown-weights", "weights.pt", sub(sub(awp_json, "version", "1"), "awp_fusion", '"add"'))
  return c
end
