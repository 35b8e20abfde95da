-- The AWP's scores of all 864 actions at one point, on the 72 x 12 angle x width grid
local cli = require("cli")
local models = require("models")
local inputs = require("inputs")
return function(argv)
  local command = "viz scoremap"
  local opt = cli.parse({
    command = command,
    usage = inputs.usage .. " --gripper NAME|PATH [--model DIR] [--point U,V] [--no-rule] --out F.png",
    summary = "Embeds all 864 actions of the gripper at one point with the Angle-Width Predictor and draws\n" ..
      "each action's distance to the success prototype (bright = near = preferred) on the 72 angles x\n" ..
      "12 widths grid, the chosen action outlined in green. When the scene has object labels (a\n" ..
      "synthetic or dataset scene), the actions the decision rule accepts are marked with dots. The\n" ..
      "point is the GPP's choice unless --point gives one.",
    options = inputs.with({
      { "gripper", arg = "NAME|PATH", help = "shipped gripper name, .lua spec or URDF sidecar", required = true },
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "point", arg = "U,V", help = "grasp point in scene pixels (default: the model's)" },
      { "no-rule", help = "do not mark the actions the decision rule accepts", flag = true },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    }),
  }, argv)
  local out = inputs.png_out(opt, command)
  local s = inputs.model_scene_gripper(opt, command)
  local grasp = s.model:predict(s.scene, s.atlas)
  local u, v = grasp.point_px[1], grasp.point_px[2]
  if opt.point then u, v = inputs.point(opt.point, command) end
  local _, ranking, distances = s.model:embeddings(s.scene, u, v, s.atlas)
  local scores = {}
  for a = 1, 864 do scores[a] = distances:get(a - 1, 0) end
  local best = ranking[1]
  local options = {
    title = ("AWP distance to prototype: %s at (%d, %d)"):format(s.gripper:name(), u, v),
    label = "distance", low_is_good = true, chosen = { best // 12, best % 12 }, widths_mm = {},
  }
  for j = 0, 11 do options.widths_mm[j + 1] = s.atlas:width_mm(j) end
  local accepted = 0
  if not opt.no_rule and #s.scene:objects() > 0 then
    options.feasible = xg.label.rule(s.atlas):check_all(s.scene, u, v)
    for a = 1, 864 do
      if options.feasible[a] then accepted = accepted + 1 end
    end
  end
  local img = xg.viz.score_map(scores, options)
  img:save(out)
  print(("wrote     %s: nearest action angle %.0f deg, width %d (%.1f mm)%s"):format(out, (best // 12) * 5,
    best % 12, s.atlas:width_mm(best % 12),
    options.feasible and (", %d of 864 actions pass the rule"):format(accepted) or ""))
end
