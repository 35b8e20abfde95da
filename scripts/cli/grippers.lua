-- List the shipped grippers with their fingers, widths and sources
local cli = require("cli")
local opt = cli.parse({
  command = "grippers",
  usage = "[--no-urdf]",
  summary = "Lists the shipped gripper specs (assets/grippers) and URDF sidecars (assets/grippers/urdf).",
  options = { { "no-urdf", help = "skip the URDF grippers (they load meshes)", flag = true } },
}, arg)

print(("%-20s %-5s %7s %15s  %s"):format("name", "kind", "fingers", "width mm", "source"))
for _, name in ipairs(xg.gripper.list({ urdf = not opt.no_urdf })) do
  local ok, g = pcall(xg.gripper.load, name)
  if ok then
    print(("%-20s %-5s %7d %7.1f-%-7.1f  %s"):format(name, g:kind(), g:fingers(), g:w_min_mm(), g:w_max_mm(), g:source()))
  else
    print(("%-20s error: %s"):format(name, tostring(g)))
  end
end
