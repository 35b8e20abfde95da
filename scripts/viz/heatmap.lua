-- The GPP heatmap of a gripper over a scene, with a colour bar
local cli = require("cli")
local models = require("models")
local inputs = require("inputs")
return function(argv)
  local command = "viz heatmap"
  local opt = cli.parse({
    command = command,
    usage = inputs.usage .. " --gripper NAME|PATH [--model DIR] [--scale 2] --out F.png",
    summary = "Runs the Grasp Point Predictor for one gripper and draws its heatmap (where the model expects\n" ..
      "the gripper to have feasible actions) over the greyed scene in the inferno colour map, with a\n" ..
      "colour bar and the chosen grasp point marked.",
    options = inputs.with({
      { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "scale", arg = "N", help = "output pixels per scene pixel", default = 2, type = "integer", min = 1, max = 8 },
      { "alpha", arg = "A", help = "weight of the colours over the scene", default = 0.6, type = "number", min = 0, max = 1 },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    }),
  }, argv)
  local out = inputs.png_out(opt, command)
  local s = inputs.model_scene_gripper(opt, command)
  local heat = s.model:heatmap(s.scene, s.atlas)
  local img = xg.viz.heatmap(heat, s.scene, { scale = opt.scale, alpha = opt.alpha,
    title = ("GPP heatmap: %s on %s"):format(s.gripper:name(), s.scene:name()), label = "GPP" })
  img:save(out)
  print(("wrote     %s (%d x %d)"):format(out, img:width(), img:height()))
end
