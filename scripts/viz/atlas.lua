-- A gripper's atlas as a contact sheet: every action's mask and path
local cli = require("cli")
return function(argv)
  local command = "viz atlas"
  local opt = cli.parse({
    command = command,
    usage = "--gripper NAME|PATH [--res-mm 1.5] [--angle-stride 6] [--tile-px 64] --out F.png",
    summary = "Draws the gripper's two-channel representation for the actions on a grid, rows = angles,\n" ..
      "columns = the 12 widths: fingertip mask red, closing path blue (the paper's Fig. 2b).",
    options = {
      { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
      { "res-mm", arg = "MM", help = "atlas resolution", default = 1.5, type = "number", min = 0.25, max = 10 },
      { "angle-stride", arg = "K", help = "every K-th of the 72 angles", default = 6, type = "integer", min = 1, max = 72 },
      { "tile-px", arg = "PX", help = "tile size", default = 64, type = "integer", min = 16, max = 512 },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    },
  }, argv)
  if not tostring(opt.out):lower():match("%.png$") then cli.fail(command, "--out must name a .png file") end
  local atlas = xg.gripper.load(opt.gripper):atlas({ res_mm = opt.res_mm })
  local img = xg.viz.atlas_sheet(atlas, { tile_px = opt.tile_px, angle_stride = opt.angle_stride })
  img:save(opt.out)
  print(("wrote     %s (%d x %d)"):format(opt.out, img:width(), img:height()))
end
