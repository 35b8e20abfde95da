-- A grasp drawn as its fingers: fingertips, closing sweep and closing arrows
local cli = require("cli")
local models = require("models")
local inputs = require("inputs")
return function(argv)
  local command = "viz footprints"
  local opt = cli.parse({
    command = command,
    usage = inputs.usage .. " --gripper NAME|PATH [--grasp grasp.json | --point U,V --angle-index I\n" ..
      "        --width-index J] [--model DIR] [--crop PX] --out F.png",
    summary = "Draws one grasp of a gripper on the scene as its fingers: each fingertip's footprint at the\n" ..
      "grasp width in its own colour, the area swept while closing in light blue, and an arrow per\n" ..
      "finger to where it stops fully closed. The grasp is the model's prediction, the one in a\n" ..
      "grasp.json (from xgrasp predict), or the action given by --point, --angle-index, --width-index.",
    options = inputs.with({
      { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
      { "model", arg = "DIR", help = "model folder (when the grasp is predicted)", default = models.default },
      { "grasp", arg = "FILE", help = "grasp.json to draw" },
      { "point", arg = "U,V", help = "grasp point in scene pixels" },
      { "angle-index", arg = "I", help = "angle index, 0..71 (5 degrees each)", type = "integer", min = 0, max = 71 },
      { "width-index", arg = "J", help = "width index, 0..11", type = "integer", min = 0, max = 11 },
      { "crop", arg = "PX", help = "square of this many scene pixels around the grasp (0: whole scene)", default = 0, type = "integer", min = 0, max = 4096 },
      { "scale", arg = "N", help = "output pixels per scene pixel", default = 3, type = "integer", min = 1, max = 8 },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    }),
  }, argv)
  local out = inputs.png_out(opt, command)
  local s = inputs.model_scene_gripper(opt, command)
  local grasp
  if opt.grasp then
    grasp = xg.json.read(opt.grasp)
    if type(grasp.point_px) ~= "table" or not grasp.angle_index or not grasp.width_index then
      cli.fail(command, ("'%s' has no point_px, angle_index and width_index"):format(opt.grasp))
    end
  elseif opt.point then
    local u, v = inputs.point(opt.point, command)
    if not opt.angle_index or not opt.width_index then
      cli.fail(command, "--point needs --angle-index and --width-index")
    end
    grasp = { point_px = { u, v }, angle_index = opt.angle_index, width_index = opt.width_index }
  else
    grasp = s.model:predict(s.scene, s.atlas)
  end
  local where = ("%s  (%d, %d)"):format(s.gripper:name(), grasp.point_px[1], grasp.point_px[2])
  local what = ("%.0f deg  width %d = %.1f mm"):format(s.atlas:angle_deg(grasp.angle_index), grasp.width_index,
    s.atlas:width_mm(grasp.width_index))
  local caption = where .. "  " .. what
  local img = xg.viz.footprints(s.scene, s.atlas, grasp, { scale = opt.scale, crop_px = opt.crop })
  img = xg.viz.caption(img, img:width() >= 480 and { caption } or { where, what })
  img:save(out)
  print(("wrote     %s (%d x %d): %s"):format(out, img:width(), img:height(), caption))
end
