-- models: where the shipped model lives, and a model folder argument resolved like a gripper name
local M = {}

M.default = "assets/models/default"

-- A relative folder that does not exist here is taken from the xgrasp home (the shipped models).
function M.resolve(dir)
  dir = dir or M.default
  if not dir:match("^/") and not xg.fs.exists(dir) and xg.fs.exists(xg.home .. "/" .. dir) then
    return xg.home .. "/" .. dir
  end
  return dir
end

return M
