-- Any action's fingertip mask (red) and closing path (blue) on the scene at a point
local cli = require("cli")
local inputs = require("inputs")
return function(argv)
  local command = "viz action"
  local opt = cli.parse({
    command = command,
    usage = inputs.usage .. " --gripper NAME|PATH --point U,V --angle-index I --width-index J\n" ..
      "        [--res-mm 1.5] [--scale 2] --out F.png",
    summary = "Draws the gripper representation G(a) of one action a = (angle index I, width index J) at a\n" ..
      "scene point: the fingertip mask in red, the closing path in blue (where they overlap, the\n" ..
      "mask). With object labels in the scene, the caption says whether the decision rule accepts it.",
    options = inputs.with({
      { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
      { "point", arg = "U,V", help = "grasp point in scene pixels", required = true },
      { "angle-index", arg = "I", help = "angle index, 0..71 (5 degrees each)", required = true, type = "integer", min = 0, max = 71 },
      { "width-index", arg = "J", help = "width index, 0..11", required = true, type = "integer", min = 0, max = 11 },
      { "res-mm", arg = "MM", help = "resolution for camera inputs", default = 1.5, type = "number", min = 0.25, max = 10 },
      { "size-px", arg = "N", help = "scene size for camera inputs", default = 224, type = "integer", min = 32, max = 2048 },
      { "scale", arg = "N", help = "output pixels per scene pixel", default = 2, type = "integer", min = 1, max = 8 },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    }),
  }, argv)
  local out = inputs.png_out(opt, command)
  local scene = inputs.scene(opt, command, { size_px = opt.size_px, res_mm = opt.res_mm })
  local u, v = inputs.point(opt.point, command)
  if u < 0 or v < 0 or u >= scene:width() or v >= scene:height() then
    cli.fail(command, ("point (%d, %d) is outside the %d x %d scene"):format(u, v, scene:width(), scene:height()))
  end
  local gripper = xg.gripper.load(opt.gripper)
  local atlas = gripper:atlas({ res_mm = scene:mm_per_px() })
  local i, j = opt.angle_index, opt.width_index
  local caption = ("%s  (%d, %d)  %.0f deg  width %d = %.1f mm"):format(gripper:name(), u, v, atlas:angle_deg(i), j,
    atlas:width_mm(j))
  if #scene:objects() > 0 then
    local c = xg.label.rule(atlas):check(scene, u, v, i, j)
    caption = caption .. ("  rule: %s (%d feasible here)"):format(c.passes and "pass" or "fail", c.feasible_actions)
  end
  local img = xg.viz.grasp_overlay(scene, atlas, { point_px = { u, v }, angle_index = i, width_index = j }, nil,
    { scale = opt.scale, caption = caption })
  img:save(out)
  print(("wrote     %s: %s"):format(out, caption))
end
