-- Writes the hostile-input corpus (docs/hostile-input.md, "Corpus"): every case file and one
-- manifest.tsv per category, deterministically.
--   xgrasp --allow-exec run tests/corpus/generate.lua tests/corpus XGRASP [CATEGORY ...]
-- XGRASP (the binary) makes the few base folders that come from xgrasp itself (a dataset, a
-- scene); --allow-exec is for that and for removing a category's old files first.
local root = assert(arg[1], "usage: generate.lua CORPUS_DIR XGRASP [CATEGORY ...]")
local xgrasp = assert(arg[2], "usage: generate.lua CORPUS_DIR XGRASP [CATEGORY ...]")
local here = xg.home .. "/tests/corpus"
local L = dofile(here .. "/lib.lua")

local all = { "meshes", "clouds", "rgbd", "jacquard", "specs", "urdf", "models", "datasets", "json", "lua" }
local wanted = {}
for i = 3, #arg do wanted[arg[i]] = true end

local function sh(cmd)
  local ok = os.execute(cmd)
  assert(ok, "failed: " .. cmd)
end
L.sh = sh
L.xgrasp = xgrasp
L.home = xg.home
L.q = function(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

local total = 0
for _, name in ipairs(all) do
  if next(wanted) == nil or wanted[name] then
    sh("rm -rf " .. L.q(root .. "/" .. name))
    local make = dofile(here .. "/gen/" .. name .. ".lua")
    local cat = make(L, root)
    total = total + cat:close()
  end
end
print(("total      %3d cases"):format(total))
