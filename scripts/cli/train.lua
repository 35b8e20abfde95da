-- Train the GPP and the AWP (or the GR-ConvNet baseline) on an XG-Dataset; checkpoints every
-- epoch, resumes after a kill
local cli = require("cli")
local progress = require("progress")

local opt = cli.parse({
  command = "train",
  usage = "--data DIR --out MODEL [--arch scene|xgrasp|grconvnet] [--epochs 10] [--resume] [--seed S]\n" ..
    "        [--threads N] [--gripper NAME] [--batch N] [--micro-batch N] [--ranks N]",
  summary = "Trains the Grasp Point Predictor (masked BCE on the labelled points) and the Angle-Width\n" ..
    "Predictor (triplet loss around the best-quality action) on a dataset from `xgrasp dataset`,\n" ..
    "for the grippers it was labelled with. Scenes are split into training and validation by\n" ..
    "scene (each scene has its own objects). After every epoch MODEL.checkpoint/ is written\n" ..
    "atomically; --resume continues from it. MODEL/ gets model.json, weights.pt, losses.csv\n" ..
    "and losses.png.\n" ..
    "With --arch grconvnet it trains the GR-ConvNet baseline instead (docs/baselines.md): quality,\n" ..
    "cos 2θ, sin 2θ and width maps from the scene, on the labels of ONE dataset gripper (--gripper,\n" ..
    "a 2-finger one), smooth-L1 losses, --batch scenes per step; --margin and --points-per-scene\n" ..
    "do not apply. Load the result with xg.grconvnet.load.\n" ..
    "With --arch scene it trains the scene network of the default `search` predictor (docs/model.md):\n" ..
    "object occupancy, where two objects meet, and a grasp-point prior, on canonical and camera views\n" ..
    "(--camera-views, default 0.75 for it, as the shipped network), --batch scenes per step (default 4), one thread by default;\n" ..
    "load it with xg.predictor.load{model = MODEL}.",
  options = {
    { "data", arg = "DIR", help = "dataset folder", required = true },
    { "out", arg = "MODEL", help = "model folder to write", required = true },
    { "arch", arg = "NAME", help = "scene (the search predictor's scene network), xgrasp (GPP + AWP) or grconvnet (the 2-finger baseline)", default = "xgrasp" },
    { "epochs", arg = "N", help = "passes over the training scenes", default = 10, type = "integer", min = 1, max = 100000 },
    { "lr", arg = "RATE", help = "Adam learning rate", default = 1e-3, type = "number", min = 1e-7, max = 1 },
    { "margin", arg = "M", help = "xgrasp: triplet margin (squared distances of unit vectors)", default = 0.5, type = "number", min = 0, max = 4 },
    { "points-per-scene", arg = "N", help = "xgrasp: AWP training points per scene and gripper per epoch (one triplet at each; all 864 actions at each for --awp-loss triplet-all)", default = 8, type = "integer", min = 1, max = 1000 },
    { "gripper", arg = "NAME", help = "grconvnet: the dataset gripper whose labels it learns (default: 2f-v1)" },
    { "batch", arg = "N", help = "grconvnet: scenes per step (default: 4)", type = "integer", min = 1, max = 1024 },
    { "val-fraction", arg = "F", help = "share of scenes held out for validation", default = 0.1, type = "number", min = 0, max = 0.9 },
    { "max-scenes", arg = "N", help = "use at most N scenes (default: all)", type = "integer", min = 1 },
    { "seed", arg = "S", help = "seed for weights, split and sampling", default = 0, type = "integer", min = 0 },
    { "threads", arg = "N", help = "torch threads, 0 = all cores (default: 0 for xgrasp, 1 for grconvnet)", type = "integer", min = 0, max = 256 },
    { "train-grippers", arg = "LIST", help = "xgrasp: dataset grippers to learn from (default: all; an ablation)" },
    { "labels", arg = "KIND", help = "xgrasp: relabelled (every feasible action) or base (one annotated grasp per point)", default = "relabelled", choices = { "relabelled", "base" } },
    { "gripper-channels", arg = "C", help = "xgrasp: both, mask or path (the other zeroed, also in predict)", default = "both", choices = { "both", "mask", "path" } },
    { "awp-loss", arg = "LOSS", help = "xgrasp: triplet, triplet-all (every action at a point), contrastive or regression; listwise (the softmax over all 864 distances to the prototype) only for --awp-fusion aligned, its default; aligned also takes triplet, contrastive and regression, not triplet-all (default: triplet, listwise for aligned)", choices = { "triplet", "triplet-all", "contrastive", "regression", "listwise" } },
    { "awp-fusion", arg = "KIND", help = "xgrasp: how the AWP fuses scene and gripper: overlap (adds the scene times the mask and the path, pixel by pixel at 6 mm and averaged per cell of the crop; docs/model.md) or add (the encoders' maps added alone); aligned: the repaired AWP, scene maps at 1.5 mm times the mask and each finger's path, summed exactly per action (docs/model.md, \"The aligned AWP\")", default = "overlap", choices = { "overlap", "add", "aligned" } },
    { "listwise-temperature", arg = "T", help = "xgrasp, --awp-fusion aligned: temperature of the listwise softmax over squared distances", default = 0.05, type = "number", min = 0.001, max = 10 },
    { "camera-views", arg = "F", help = "xgrasp, scene: share of training steps on the scene rebuilt from its noisy camera frame (needs a dataset with camera views; default 0, 0.75 for scene)", type = "number", min = 0, max = 1 },
    { "colour-dropout", arg = "F", help = "scene: share of training samples whose colour is replaced by a depth-only frame's (grey 128 where measured, 0 elsewhere), so depth alone works; default 0.25", type = "number", min = 0, max = 1 },
    { "colour-jitter", arg = "J", help = "scene: the other samples' contrast and per-channel gains in 1 +- J, brightness +- J/2, and with probability J the B, G, R channels permuted (0: off; default 0.3)", type = "number", min = 0, max = 1 },
    { "micro-batch", arg = "N", help = "scene: scenes per forward/backward pass; --batch must be a multiple (default: --batch)", type = "integer", min = 1, max = 1024 },
    { "ranks", arg = "N", help = "scene: data-parallel over N local processes (Gloo on 127.0.0.1; needs --batch / --micro-batch >= N); on a cluster, torchrun's variables instead (docs/cluster.md)", type = "integer", min = 1, max = 256 },
    { "rank-timeout", arg = "S", help = "scene, data-parallel: seconds a rank waits for the others before it fails, naming those gone", default = 30, type = "number", min = 1, max = 3600 },
    { "resume", help = "continue from MODEL.checkpoint when it exists", flag = true },
    { "notes", arg = "TEXT", help = "free text stored in model.json" },
  },
}, arg)
if opt.arch ~= "xgrasp" and opt.arch ~= "grconvnet" and opt.arch ~= "scene" then
  cli.fail("train", ("--arch must be scene, xgrasp or grconvnet, got '%s'"):format(opt.arch))
end
local distributed = os.getenv("WORLD_SIZE") ~= nil
if opt.arch ~= "scene" and (opt.ranks or opt.micro_batch or distributed) then
  cli.fail("train", "--ranks, --micro-batch and data-parallel ranks (WORLD_SIZE) are for --arch scene")
end
if opt.arch == "scene" and opt.ranks and opt.ranks > 1 then
  if distributed then cli.fail("train", "--ranks starts its own ranks; it cannot run under a launcher that set WORLD_SIZE") end
  -- The same command without --ranks, as every rank runs it.
  local args, k = {}, 1
  while k <= #arg do
    if arg[k] == "--ranks" then k = k + 2
    elseif arg[k]:match("^%-%-ranks=") then k = k + 1
    else args[#args + 1] = arg[k]; k = k + 1 end
  end
  print(("train     %d ranks on this machine (Gloo over 127.0.0.1); rank 0 reports"):format(opt.ranks))
  local code, summary = xg.predictor.train_ranks(opt.ranks, args)
  if code ~= 0 then
    io.stderr:write("train: the data-parallel run failed: " .. summary .. "\n")
    xg.exit(code)
  end
  xg.exit(0)
end
if opt.arch == "scene" then
  if opt.train_grippers or opt.labels ~= "relabelled" or opt.gripper_channels ~= "both" or (opt.awp_loss or "triplet") ~= "triplet"
      or opt.gripper then
    cli.fail("train", "--train-grippers, --labels, --gripper-channels, --awp-loss and --gripper are not options of --arch scene")
  end
  local on_step, on_epoch = progress.training(function(p) return ("loss %.4f"):format(p.loss) end,
    function(e)
      return ("epoch %3d  loss %.4f / %.4f (train / val)  occupancy IoU %.3f canonical, %.3f camera  %.0f s"):format(
        e.epoch, e.train, e.val, e.iou_canonical, e.iou_camera, e.seconds)
    end)
  local history = xg.predictor.train({
    data = opt.data, out = opt.out, epochs = opt.epochs, lr = opt.lr, batch = opt.batch or 4,
    val_fraction = opt.val_fraction, camera_views = opt.camera_views or 0.75, max_scenes = opt.max_scenes or -1,
    seed = opt.seed, threads = opt.threads or 1, resume = opt.resume, progress = on_step, epoch = on_epoch,
    micro_batch = opt.micro_batch or 0, rank_timeout = opt.rank_timeout,
    colour_dropout = opt.colour_dropout, colour_jitter = opt.colour_jitter,
  })
  local last = history[#history]
  if last.rank ~= 0 then return end  -- rank 0 writes and reports
  if last.world_size > 1 then
    local steps, reduce, seconds = 0, 0, 0
    for _, e in ipairs(history) do steps, reduce, seconds = steps + e.steps, reduce + e.all_reduce_seconds, seconds + e.seconds end
    print(("ranks     %d: %d steps, all-reduce %.1f ms per step of %.0f ms (rank 0's wait included)"):format(
      last.world_size, steps, 1000 * reduce / math.max(steps, 1), 1000 * seconds / math.max(steps, 1)))
  end
  if opt.notes then
    local meta = xg.json.read(opt.out .. "/model.json")
    meta.notes = opt.notes
    xg.json.write(opt.out .. "/model.json", meta)
  end
  xg.predictor.load({ model = opt.out })  -- what was written loads
  local x, tr, va, ic, im = {}, {}, {}, {}, {}
  for k, e in ipairs(history) do x[k], tr[k], va[k], ic[k], im[k] = e.epoch, e.train, e.val, e.iou_canonical, e.iou_camera end
  local series = { { name = "train loss", x = x, y = tr } }
  if opt.val_fraction > 0 then
    series[2] = { name = "val loss", x = x, y = va }
    series[3] = { name = "IoU canonical", x = x, y = ic }
    series[4] = { name = "IoU camera", x = x, y = im }
  end
  local png = opt.out .. "/losses.png"
  xg.viz.plot({ series = series, title = "xgrasp train --arch scene: " .. opt.data, x_label = "epoch",
    y_label = "loss / IoU" }):save(png)
  print(("model     %s (scene network, %d epochs; last: loss %.4f / %.4f, IoU %.3f / %.3f)"):format(opt.out,
    #history, last.train, last.val, last.iou_canonical, last.iou_camera))
  print("curves    " .. opt.out .. "/losses.csv, " .. png)
  return
end
if opt.colour_dropout or opt.colour_jitter then
  cli.fail("train", "--colour-dropout and --colour-jitter are options of --arch scene")
end
if opt.arch == "xgrasp" and (opt.gripper or opt.batch) then
  cli.fail("train", "--gripper and --batch are options of --arch grconvnet")
end
if opt.arch == "grconvnet" and (opt.train_grippers or opt.labels ~= "relabelled" or
    opt.gripper_channels ~= "both" or (opt.awp_loss or "triplet") ~= "triplet" or opt.camera_views) then
  cli.fail("train", "--train-grippers, --labels, --gripper-channels, --awp-loss and --camera-views are options of --arch xgrasp")
end

local function set_notes()
  if opt.notes then  -- notes live in model.json only (the weights checksum does not cover them)
    local meta = xg.json.read(opt.out .. "/model.json")
    meta.notes = opt.notes
    xg.json.write(opt.out .. "/model.json", meta)
  end
end

if opt.arch == "grconvnet" then
  local on_step, on_epoch = progress.training(function(p) return ("loss %.4f"):format(p.loss) end,
    function(e)
      return ("epoch %3d  loss %.4f / %.4f  (quality %.4f / %.4f, angle %.4f / %.4f, width %.4f / %.4f; "
        .. "train / val)  %.0f s"):format(e.epoch, e.train, e.val, e.quality_train, e.quality_val,
        e.angle_train, e.angle_val, e.width_train, e.width_val, e.seconds)
    end)
  local history = xg.grconvnet.train({
    data = opt.data, out = opt.out, gripper = opt.gripper or "2f-v1", epochs = opt.epochs, lr = opt.lr,
    batch = opt.batch or 4, val_fraction = opt.val_fraction, max_scenes = opt.max_scenes or -1,
    seed = opt.seed, threads = opt.threads or 1, resume = opt.resume, progress = on_step, epoch = on_epoch,
  })
  set_notes()
  xg.grconvnet.load(opt.out)  -- what was written loads
  local x, series = {}, {}
  local keys = { { "train", "total train" }, { "quality_train", "quality train" },
    { "angle_train", "angle train" }, { "width_train", "width train" } }
  if opt.val_fraction > 0 then keys[#keys + 1] = { "val", "total val" } end
  for k, e in ipairs(history) do x[k] = e.epoch end
  for _, kv in ipairs(keys) do
    local y = {}
    for k, e in ipairs(history) do y[k] = e[kv[1]] end
    series[#series + 1] = { name = kv[2], x = x, y = y }
  end
  local png = opt.out .. "/losses.png"
  xg.viz.plot({ series = series, title = "xgrasp train --arch grconvnet: " .. opt.data, x_label = "epoch",
    y_label = "smooth-L1 loss" }):save(png)
  local last = history[#history]
  print(("model     %s (GR-ConvNet, %d epochs; last: loss %.4f / %.4f)"):format(opt.out, #history,
    last.train, last.val))
  print("curves    " .. opt.out .. "/losses.csv, " .. png)
  return
end

local function loss_plot(history)
  local x, gt, gv, at, av = {}, {}, {}, {}, {}
  for k, e in ipairs(history) do
    x[k], gt[k], gv[k], at[k], av[k] = e.epoch, e.gpp_train, e.gpp_val, e.awp_train, e.awp_val
  end
  local series = { { name = "GPP train", x = x, y = gt }, { name = "AWP train", x = x, y = at } }
  if opt.val_fraction > 0 then
    series[3] = { name = "GPP val", x = x, y = gv }
    series[4] = { name = "AWP val", x = x, y = av }
  end
  return xg.viz.plot({ series = series, title = "xgrasp train: " .. opt.data, x_label = "epoch",
    y_label = "loss" })
end

local on_step, on_epoch = progress.training(
  function(p) return ("gpp %.4f awp %.4f"):format(p.gpp_loss, p.awp_loss) end,
  function(e)
    local hit = e.awp_val_hit >= 0 and ("  awp val hit %.1f %%"):format(100 * e.awp_val_hit) or ""
    return ("epoch %3d  gpp %.4f / %.4f  awp %.4f / %.4f  (train / val)%s  %.0f s"):format(
      e.epoch, e.gpp_train, e.gpp_val, e.awp_train, e.awp_val, hit, e.seconds)
  end)
local history = xg.model.train({
  data = opt.data, out = opt.out, epochs = opt.epochs, lr = opt.lr, margin = opt.margin,
  points_per_scene = opt.points_per_scene, val_fraction = opt.val_fraction,
  max_scenes = opt.max_scenes or -1, seed = opt.seed, threads = opt.threads or 0, resume = opt.resume,
  grippers = opt.train_grippers and cli.list(opt.train_grippers) or nil, labels = opt.labels,
  gripper_channels = opt.gripper_channels,
  awp_loss = opt.awp_loss or (opt.awp_fusion == "aligned" and "listwise" or "triplet"),
  camera_views = opt.camera_views or 0,
  awp_overlap = opt.awp_fusion == "overlap", awp_aligned = opt.awp_fusion == "aligned",
  listwise_temperature = opt.listwise_temperature,
  progress = on_step, epoch = on_epoch,
})

set_notes()
xg.model.load(opt.out)  -- what was written loads
local png = opt.out .. "/losses.png"
loss_plot(history):save(png)
local last = history[#history]
print(("model     %s (%d epochs; last: gpp %.4f / %.4f, awp %.4f / %.4f)"):format(opt.out, #history,
  last.gpp_train, last.gpp_val, last.awp_train, last.awp_val))
print("curves    " .. opt.out .. "/losses.csv, " .. png)
