-- Compute a gripper's G(a) atlas (864 masks + paths); write its contact sheet and cache file
local cli = require("cli")

local opt = cli.parse({
  command = "atlas",
  usage = "--gripper NAME|PATH [--res-mm 1.5] --out DIR",
  summary = "Computes the gripper image G(a) for all 72 angles x 12 widths (mask red, path blue)\n" ..
    "and writes a contact sheet like the paper's Fig. 2(b) and the atlas cache file.",
  options = {
    { "gripper", arg = "NAME|PATH", help = "shipped gripper name or a .lua spec / URDF sidecar", required = true },
    { "res-mm", arg = "MM", help = "resolution in mm per pixel", default = 1.5, type = "number", min = 0.1, max = 50 },
    { "out", arg = "DIR", help = "output folder (created)", required = true },
    { "tile-px", arg = "PX", help = "tile size on the contact sheet", default = 64, type = "integer", min = 8, max = 512 },
    { "angle-stride", arg = "K", help = "draw every K-th angle on the sheet", default = 1, type = "integer", min = 1, max = 72 },
    { "no-cache", help = "recompute even when the cache has this atlas", flag = true },
  },
  epilog = "Shipped grippers: " .. table.concat(xg.gripper.list(), ", "),
}, arg)

local gripper = xg.gripper.load(opt.gripper)
local t0 = xg.time.now()
local atlas, hit = gripper:atlas({ res_mm = opt.res_mm, cache = not opt.no_cache })
local ms = (xg.time.now() - t0) * 1000

xg.fs.mkdir(opt.out)
local name = xg.fs.safe_name(gripper:name())
local sheet_path = opt.out .. "/" .. name .. "-atlas.png"
local cache_path = opt.out .. "/" .. name .. ".xga"
atlas:sheet({ tile_px = opt.tile_px, angle_stride = opt.angle_stride }):save(sheet_path)
atlas:save(cache_path)

print(("gripper   %s (%s, %d fingers), widths %.1f-%.1f mm"):format(
  name, gripper:kind(), gripper:fingers(), gripper:w_min_mm(), gripper:w_max_mm()))
print(("atlas     864 actions x {mask, path}, %d x %d px at %.2f mm/px, %s in %.0f ms"):format(
  atlas:size(), atlas:size(), atlas:mm_per_px(), hit and "from cache" or "computed", ms))
print("sheet     " .. sheet_path)
print("cache     " .. cache_path)
