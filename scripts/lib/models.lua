-- models: where the shipped model lives, and a model folder argument resolved like a gripper name
local M = {}

M.default = "assets/models/default"

-- A relative folder that does not exist here is looked up by name: "assets/models/NAME" or
-- "models/NAME" as models/NAME in $XGRASP_PATH, the user's folder and the shipped assets
-- (xg.search_paths()), and any other relative folder in the xgrasp home.
function M.resolve(dir)
  dir = dir or M.default
  if dir:match("^/") or xg.fs.exists(dir) then return dir end
  local name = dir:match("^assets/models/(.+)$") or dir:match("^models/(.+)$")
  if name then
    for _, root in ipairs(xg.search_paths()) do
      local candidate = root.path .. "/models/" .. name
      if xg.fs.exists(candidate) then return candidate end
    end
  end
  if xg.fs.exists(xg.home .. "/" .. dir) then return xg.home .. "/" .. dir end
  return dir
end

return M
