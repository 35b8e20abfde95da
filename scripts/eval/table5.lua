-- Table 5 (the paper's gripper-representation ablation): which channels of G(a) the model sees.
local ablation = require("ablation")

return function(argv)
  ablation.run(argv, {
    number = 5,
    title = "gripper features (rule success %, novel grippers)",
    what = "Gripper features",
    column = "Gripper input",
    summary = "The paper's Table 5: the gripper representation reduced to the fingertip masks only or the\n" ..
      "closing paths only (the other channel zeroed in training and in prediction), against both.",
    rows = {
      { key = "mask", label = "mask only", train = { gripper_channels = "mask" },
        note = "fingertip masks; the path channel is zero for the GPP and the AWP" },
      { key = "path", label = "path only", train = { gripper_channels = "path" },
        note = "closing paths; the mask channel is zero" },
      { key = "both", label = "mask + path", train = {}, note = "both channels (the shipped recipe)" },
    },
  })
end
