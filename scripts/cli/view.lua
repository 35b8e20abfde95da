-- Interactive view: the scene, the heatmap and a grasp; keys step the gripper, angle, width, point
local cli = require("cli")
local models = require("models")
local inputs = require("inputs")

local keys_help = {
  "keys",
  "  a / d     angle -5 / +5 deg",
  "  A / D     angle -45 / +45 deg",
  "  w / s     width +1 / -1 step",
  "  i j k l   move the point (2 px):",
  "            up / left / down / right",
  "  arrows    the same",
  "  n / b     next / previous action",
  "            in the AWP ranking",
  "  p         back to the predicted grasp",
  "  g / G     next / previous gripper",
  "  f         fingers / mask and path",
  "  o         save the current view as PNG",
  "  ?         show / hide these keys",
  "  q, Esc    quit",
}

local opt = cli.parse({
  command = "view",
  usage = inputs.usage .. " --gripper NAME|PATH\n        [--grippers LIST] [--model DIR] [--save-dir DIR]",
  summary = "Opens a window with the scene, the GPP heatmap and the predicted grasp for a gripper. Keys step\n" ..
    "the gripper, the angle, the width and the point and show that action's mask (red) and path\n" ..
    "(blue), its AWP rank and distance and, on scenes with object labels, whether the decision\n" ..
    "rule accepts it; 'o' saves the view to PNG, '?' lists the keys. Needs a display ($DISPLAY;\n" ..
    "Xvfb works). Each change prints one line on stdout.",
  options = inputs.with({
    { "gripper", arg = "NAME|PATH", help = "the first gripper shown", required = true },
    { "grippers", arg = "LIST", help = "comma-separated grippers g / G cycles through (default: the shipped ones)" },
    { "model", arg = "DIR", help = "model folder", default = models.default },
    { "save-dir", arg = "DIR", help = "where 'o' writes view-NNN.png", default = "." },
    { "scale", arg = "N", help = "output pixels per scene pixel", default = 2, type = "integer", min = 1, max = 6 },
  }),
  epilog = table.concat(keys_help, "\n"),
}, arg)

if not xg.window.available() then
  cli.fail("view", "no display: $DISPLAY is not set (run it on a desktop, or under Xvfb)")
end
local model = xg.model.load(models.resolve(opt.model))
local meta = model:meta()
if not meta.trained then cli.fail("view", "model '" .. opt.model .. "' has no prototype (never trained)") end
local scene = inputs.scene(opt, "view", { size_px = meta.scene_px, res_mm = meta.mm_per_px })
local labelled = #scene:objects() > 0

local names = { opt.gripper }
for _, n in ipairs(opt.grippers and cli.list(opt.grippers) or xg.gripper.list()) do
  if n ~= opt.gripper then names[#names + 1] = n end
end

local shipped = {}
for _, n in ipairs(xg.gripper.list()) do shipped[n] = true end
for _, n in ipairs(names) do
  if not shipped[n] and not xg.fs.exists(n) then
    cli.fail("view", ("unknown gripper '%s' (not shipped, and no such file)"):format(n))
  end
end

local grippers = {}  -- per name: {gripper, atlas, grasp, heat, rule}, loaded on first use
local function gripper_state(name)
  if not grippers[name] then
    local g = xg.gripper.load(name)
    local atlas = g:atlas({ res_mm = meta.mm_per_px })
    local grasp, heat = model:predict(scene, atlas)
    grippers[name] = { gripper = g, atlas = atlas, grasp = grasp, heat = heat,
      rule = labelled and xg.label.rule(atlas) or nil }
  end
  return grippers[name]
end

local state = { g = 1, u = 0, v = 0, i = 0, j = 0, fingers = false, help = false, saved = 0 }
local ranking, distances, rank_of = nil, nil, {}

local function embed()
  local gs = gripper_state(names[state.g])
  local _
  _, ranking, distances = model:embeddings(scene, state.u, state.v, gs.atlas)
  rank_of = {}
  for k, a in ipairs(ranking) do rank_of[a] = k end
end

local function to_predicted()
  local gs = gripper_state(names[state.g])
  state.u, state.v = gs.grasp.point_px[1], gs.grasp.point_px[2]
  state.i, state.j = gs.grasp.angle_index, gs.grasp.width_index
  embed()
end

local function describe()
  local gs = gripper_state(names[state.g])
  local a = state.i * 12 + state.j
  local text = ("%s  (%d, %d)  %3.0f deg  width %d = %.1f mm  AWP rank %d/864  distance %.3f"):format(
    gs.gripper:name(), state.u, state.v, gs.atlas:angle_deg(state.i), state.j, gs.atlas:width_mm(state.j),
    rank_of[a] or 0, distances and distances:get(a, 0) or 0)
  if gs.rule then
    local ok = gs.rule:check(scene, state.u, state.v, state.i, state.j).passes
    text = text .. "  rule " .. (ok and "pass" or "fail")
  end
  return text
end

local function render()
  local gs = gripper_state(names[state.g])
  local grasp = { point_px = { state.u, state.v }, angle_index = state.i, width_index = state.j }
  local caption = describe()
  local img
  if state.fingers then
    local left = xg.viz.footprints(scene, gs.atlas, grasp, { scale = opt.scale })
    local right = xg.viz.heatmap(gs.heat, scene, { scale = opt.scale, label = "GPP", colour_bar = false })
    img = xg.image.hconcat({ left, right })
  else
    img = xg.viz.grasp_overlay(scene, gs.atlas, grasp, gs.heat, { scale = opt.scale })
  end
  if state.help then
    img = xg.image.hconcat({ img, xg.viz.text_panel(keys_help, { width = 330, height = img:height() }) })
  end
  img = xg.viz.caption(img, caption)
  return img, caption
end

local title = "xgrasp view"
to_predicted()
local view, caption = render()
xg.window.show(title, view)
print("view      " .. caption)
io.stdout:flush()

local function clamp(x, lo, hi) return math.max(lo, math.min(hi, x)) end
while true do
  local key = xg.window.wait_key(0)
  if key == nil or key == "q" or key == "escape" then break end
  local changed, moved = true, false
  if key == "a" then state.i = (state.i + 71) % 72
  elseif key == "d" then state.i = (state.i + 1) % 72
  elseif key == "A" then state.i = (state.i + 63) % 72
  elseif key == "D" then state.i = (state.i + 9) % 72
  elseif key == "w" then state.j = clamp(state.j + 1, 0, 11)
  elseif key == "s" then state.j = clamp(state.j - 1, 0, 11)
  elseif key == "i" or key == "up" then state.v, moved = clamp(state.v - 2, 0, scene:height() - 1), true
  elseif key == "k" or key == "down" then state.v, moved = clamp(state.v + 2, 0, scene:height() - 1), true
  elseif key == "j" or key == "left" then state.u, moved = clamp(state.u - 2, 0, scene:width() - 1), true
  elseif key == "l" or key == "right" then state.u, moved = clamp(state.u + 2, 0, scene:width() - 1), true
  elseif key == "n" or key == "b" then
    local a = state.i * 12 + state.j
    local k = clamp((rank_of[a] or 1) + (key == "n" and 1 or -1), 1, #ranking)
    state.i, state.j = ranking[k] // 12, ranking[k] % 12
  elseif key == "p" then to_predicted()
  elseif key == "g" or key == "G" then
    state.g = (state.g - 1 + (key == "g" and 1 or -1)) % #names + 1
    to_predicted()
  elseif key == "f" then state.fingers = not state.fingers
  elseif key == "?" then state.help = not state.help
  elseif key == "o" then
    xg.fs.mkdir(opt.save_dir)
    state.saved = state.saved + 1
    local file = ("%s/view-%03d.png"):format(opt.save_dir, state.saved)
    view:save(file)
    print("saved     " .. file)
    changed = false
  else
    changed = false
  end
  if moved then embed() end
  if changed then
    view, caption = render()
    xg.window.show(title, view)
    print("view      " .. caption)
  end
  io.stdout:flush()
end
xg.window.close()
