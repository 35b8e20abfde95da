-- URDF grippers (a sidecar .lua naming the closing joints, the URDF, its meshes) for
-- `xgrasp gripper check SIDECAR`: missing joints, cycles, two parents, NaN origins, meshes that
-- are NaN, a point, collinear or random bytes, mesh scale 0, urdf paths pointing outside.
return function(L, root)
  local function pick(v, default) if v == nil then return default end return v end
  local c = L.category(root, "urdf", "URDF grippers and sidecars through xgrasp gripper check")

  -- Two 10 x 20 x 30 mm fingers on opposed prismatic joints (jr mimics jl).
  local function urdf(o)
    o = o or {}
    local geom = o.geom or "<box size='0.01 0.02 0.03'/>"
    local geom_r = o.geom_r or geom
    local function link(name, x, g)
      return ("<link name='%s'><collision><origin xyz='%s 0 %s'/><geometry>%s</geometry></collision></link>")
          :format(name, x, o.origin_z or "0.015", g)
    end
    local jl = o.jl or ("<joint name='jl' type='%s'><parent link='palm'/><child link='l'/><axis xyz='%s'/>" ..
      "<limit lower='0' upper='0.05' effort='1' velocity='1'/>%s</joint>"):format(o.jl_type or "prismatic", o.axis or "-1 0 0", o.jl_mimic or "")
    local jr = o.jr or ("<joint name='jr' type='prismatic'><parent link='palm'/><child link='r'/><axis xyz='1 0 0'/>" ..
      "<limit lower='0' upper='0.05' effort='1' velocity='1'/><mimic joint='%s'/></joint>"):format(o.jr_mimic or "jl")
    return "<?xml version='1.0'?>\n<robot name='corpus'>" .. (o.palm or "<link name='palm'/>") ..
        link("l", o.lx or "-0.005", geom) .. link("r", "0.005", geom_r) .. jl .. jr .. (o.extra or "") .. "</robot>\n"
  end
  local function sidecar(o)
    o = o or {}
    local f = {
      { "name", pick(o.name, '"corpus-urdf"') }, { "source", '"hostile-input corpus"' },
      { "urdf", pick(o.urdf, '"model.urdf"') }, { "joints", pick(o.joints, "{ jl = { open = 0.03, closed = 0.005 } }") },
      { "approach", pick(o.approach, "{ 0, 0, 1 }") }, { "closing_axis", pick(o.closing, "{ 1, 0, 0 }") },
      { "w_min_mm", pick(o.w_min, "10") }, { "w_max_mm", pick(o.w_max, "60") }, { "band_mm", pick(o.band, "10") },
    }
    local t = { "return {" }
    for _, kv in ipairs(f) do if kv[2] ~= false then t[#t + 1] = "  " .. kv[1] .. " = " .. kv[2] .. "," end end
    return table.concat(t, "\n") .. "\n" .. (o.extra or "") .. "}\n"
  end
  -- A finger mesh: a 10 x 20 x 30 mm box in millimetres, centred on x, resting on z = 0.
  local FV = { { -5, -10, 0 }, { 5, -10, 0 }, { 5, 10, 0 }, { -5, 10, 0 }, { -5, -10, 30 }, { 5, -10, 30 }, { 5, 10, 30 }, { -5, 10, 30 } }
  local FF = { { 1, 3, 2 }, { 1, 4, 3 }, { 5, 6, 7 }, { 5, 7, 8 }, { 1, 2, 6 }, { 1, 6, 5 }, { 2, 3, 7 }, { 2, 7, 6 }, { 3, 4, 8 }, { 3, 8, 7 }, { 4, 1, 5 }, { 4, 5, 8 } }
  local function stl(verts)
    local t = { ("corpus finger"):rep(1) .. ("\0"):rep(80 - 13), string.pack("<I4", #FF) }
    for _, f in ipairs(FF) do
      local a, b, d = verts[f[1]], verts[f[2]], verts[f[3]]
      t[#t + 1] = string.pack("<ffffffffffffI2", 0, 0, 0, a[1], a[2], a[3], b[1], b[2], b[3], d[1], d[2], d[3], 0)
    end
    return table.concat(t)
  end
  local function obj(verts)
    local t = {}
    for _, v in ipairs(verts) do t[#t + 1] = ("v %s %s %s"):format(v[1], v[2], v[3]) end
    for _, f in ipairs(FF) do t[#t + 1] = ("f %d %d %d"):format(f[1], f[2], f[3]) end
    return table.concat(t, "\n") .. "\n"
  end
  local function map(fn)
    local out = {}
    for i, v in ipairs(FV) do out[i] = fn(v, i) end
    return out
  end
  local mesh_geom = function(file, scale) return ("<mesh filename='%s' scale='%s'/>"):format(file, scale or "0.001 0.001 0.001") end

  -- A case: folder ID/ with sidecar.lua, model.urdf and optional meshes.
  local function case(id, expect, needle, o)
    o = o or {}
    c:file(id .. "/sidecar.lua", o.sidecar_text or sidecar(o.sidecar))
    if o.urdf_text ~= false then c:file(id .. "/model.urdf", o.urdf_text or urdf(o.urdf)) end
    for name, bytes in pairs(o.files or {}) do c:file(id .. "/" .. name, bytes) end
    c:case(id, expect, expect == "refused" and (needle or "sidecar.lua") or "-", "{x} gripper check {d}/" .. id .. "/sidecar.lua")
  end
  local function mesh_case(id, expect, needle, bytes, scale, name)
    name = name or "finger.stl"
    case(id, expect, needle or name, { urdf = { geom = mesh_geom("meshes/" .. name, scale), origin_z = "0" }, files = { ["meshes/" .. name] = bytes } })
  end

  -- Valid (accepted).
  case("valid-boxes", "accepted")
  mesh_case("valid-stl-mesh", "accepted", nil, stl(FV))
  mesh_case("valid-obj-mesh", "accepted", nil, obj(FV), nil, "finger.obj")
  case("valid-extra-link", "accepted", nil, { urdf = { extra = "<link name='camera'/><joint name='jc' type='fixed'><parent link='palm'/><child link='camera'/></joint>" } })
  case("valid-fingers-declared", "accepted", nil, { sidecar = { extra = "  fingers = 2,\n" } })

  -- Sidecars.
  case("sidecar-syntax", "refused", nil, { sidecar_text = "return { name = 'x',\n" })
  case("sidecar-no-urdf", "refused", "urdf", { sidecar = { urdf = false } })
  case("sidecar-urdf-missing", "refused", "gone.urdf", { sidecar = { urdf = '"gone.urdf"' } })
  case("sidecar-urdf-etc-passwd", "refused", "passwd", { sidecar = { urdf = '"/etc/passwd"' } })
  case("sidecar-urdf-outside", "refused", "outside.urdf", { sidecar = { urdf = '"../../../../../../../../tmp/outside.urdf"' } })
  case("sidecar-urdf-folder", "refused", "meshes", { sidecar = { urdf = '"meshes"' }, files = { ["meshes/.keep"] = "" } })
  case("sidecar-no-joints", "refused", "joints", { sidecar = { joints = false } })
  case("sidecar-joints-empty", "refused", "joints", { sidecar = { joints = "{}" } })
  case("sidecar-joint-unknown", "refused", "nosuch", { sidecar = { joints = "{ nosuch = { open = 0.03, closed = 0.005 } }" } })
  case("sidecar-joint-open-equals-closed", "refused", "does not move", { sidecar = { joints = "{ jl = { open = 0.01, closed = 0.01 } }" } })
  case("sidecar-joint-nan", "refused", "jl", { sidecar = { joints = "{ jl = { open = 0/0, closed = 0.005 } }" } })
  case("sidecar-joint-string", "refused", "jl", { sidecar = { joints = "{ jl = 'open' }" } })
  case("sidecar-approach-parallel", "refused", "approach", { sidecar = { approach = "{ 1, 0, 0 }" } })
  case("sidecar-approach-zero", "refused", "approach", { sidecar = { approach = "{ 0, 0, 0 }" } })
  case("sidecar-approach-nan", "refused", "approach", { sidecar = { approach = "{ 0, 0/0, 1 }" } })
  case("sidecar-widths-reversed", "refused", "w_min", { sidecar = { w_min = "60", w_max = "10" } })
  case("sidecar-band-zero", "refused", "band_mm", { sidecar = { band = "0" } })
  case("sidecar-fingers-mismatch", "refused", "fingers", { sidecar = { extra = "  fingers = 3,\n" } })
  case("sidecar-finger-link-unknown", "refused", "nolink", { sidecar = { extra = "  finger_links = { 'nolink' },\n" } })
  case("sidecar-hold-unknown", "refused", "nojoint", { sidecar = { extra = "  hold = { nojoint = 1 },\n" } })
  case("sidecar-name-path", "refused", "name", { sidecar = { name = '"../../outside/pwned"' } })
  case("sidecar-loop", "refused", nil, { sidecar_text = "while true do end\n" })

  -- URDF structure.
  case("urdf-empty", "refused", "model.urdf", { urdf_text = "" })
  case("urdf-not-xml", "refused", "model.urdf", { urdf_text = L.random(12).bytes(400) })
  case("urdf-truncated", "refused", "model.urdf", { urdf_text = urdf():sub(1, 300) })
  case("urdf-missing-closing-joint", "refused", "model.urdf", { urdf = { jl = "", jr = "<joint name='jr' type='prismatic'><parent link='palm'/><child link='r'/><axis xyz='1 0 0'/><limit lower='0' upper='0.05' effort='1' velocity='1'/></joint>" } })
  case("urdf-cycle", "refused", "model.urdf", { urdf = { extra = "<joint name='back' type='fixed'><parent link='l'/><child link='palm'/></joint>" } })
  case("urdf-two-parents", "refused", "parents", { urdf = { extra = "<joint name='second' type='fixed'><parent link='r'/><child link='l'/></joint>" } })
  case("urdf-nan-origin", "refused", "sidecar.lua", { urdf = { origin_z = "nan" } })
  case("urdf-nan-axis", "refused", "model.urdf", { urdf = { axis = "nan 0 0" } })
  case("urdf-zero-axis", "refused", "joints", { urdf = { axis = "0 0 0" } })
  case("urdf-closing-joint-fixed", "refused", "jl", { urdf = { jl_type = "fixed" } })
  case("urdf-mimic-unknown", "refused", "joints", { urdf = { jr_mimic = "nosuch" } })
  case("urdf-no-links", "refused", "model.urdf", { urdf_text = "<robot name='empty'/>\n" })
  case("urdf-no-geometry", "refused", "sidecar.lua", { urdf = { geom = "" } })
  case("urdf-box-zero", "refused", "sidecar.lua", { urdf = { geom = "<box size='0 0 0'/>" } })
  case("urdf-box-nan", "refused", "sidecar.lua", { urdf = { geom = "<box size='nan 0.02 0.03'/>" } })
  case("urdf-entity-bomb", "refused", "model.urdf", { urdf_text = "<?xml version='1.0'?><!DOCTYPE r [<!ENTITY a 'aaaaaaaaaa'><!ENTITY b '&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;'><!ENTITY c '&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;'><!ENTITY d '&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;'>]><robot name='&d;'/>\n" })
  do
    local deep = { "<robot name='deep'>" }
    for _ = 1, 5000 do deep[#deep + 1] = "<a>" end
    for _ = 1, 5000 do deep[#deep + 1] = "</a>" end
    deep[#deep + 1] = "</robot>\n"
    case("urdf-deep-xml", "refused", "model.urdf", { urdf_text = table.concat(deep) })
    local chain = { "<robot name='chain'><link name='l0'/>" }
    for k = 1, 10001 do
      chain[#chain + 1] = ("<link name='l%d'/>"):format(k)
    end
    chain[#chain + 1] = "</robot>\n"
    case("urdf-10001-links", "refused", "model.urdf", { urdf_text = table.concat(chain) })
  end

  -- Finger meshes.
  mesh_case("mesh-missing", "refused", "gone.stl", nil, nil, "gone.stl")
  mesh_case("mesh-random-bytes", "refused", nil, L.random(13).bytes(684))
  mesh_case("mesh-nan", "refused", nil, stl(map(function(v) return { 0 / 0, v[2], v[3] } end)))
  mesh_case("mesh-inf", "refused", nil, stl(map(function(v, i) return i == 1 and { math.huge, v[2], v[3] } or v end)))
  mesh_case("mesh-point", "refused", "sidecar.lua", stl(map(function() return { 1, 1, 1 } end)))
  mesh_case("mesh-collinear", "refused", "sidecar.lua", stl(map(function(v, i) return { i, 0, 0 } end)))
  mesh_case("mesh-truncated", "refused", nil, stl(FV):sub(1, 300))
  mesh_case("mesh-scale-zero", "refused", "sidecar.lua", stl(FV), "0 0 0")
  case("mesh-absolute-outside", "refused", "passwd", { urdf = { geom = mesh_geom("/etc/passwd"), origin_z = "0" } })
  case("mesh-package-unknown", "refused", "package://", { urdf = { geom = mesh_geom("package://nosuch/finger.stl"), origin_z = "0" } })
  return c
end
