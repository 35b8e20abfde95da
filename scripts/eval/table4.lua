-- Table 4 (the paper's training-set ablation): which labels the model learns from.
local ablation = require("ablation")

return function(argv)
  ablation.run(argv, {
    number = 4,
    title = "training-set composition (rule success %, novel grippers)",
    what = "Training-set composition",
    column = "Training labels",
    summary = "The paper's Table 4: the same model trained on 2-finger labels of the base grasps only (no\n" ..
      "relabelling: one annotated grasp per point), on relabelled 2-finger labels, on 2- and 3-finger\n" ..
      "labels, and on all five training grippers.",
    rows = {
      { key = "2f_base", label = "2f, base grasps only", train = { grippers = { "2f-v1" }, labels = "base" },
        note = "2f-v1 only; per point one annotated grasp (the best width at the middle angle of its widest feasible run, its wider openings and the opposite angle), everything else a failure" },
      { key = "2f", label = "2f relabelled", train = { grippers = { "2f-v1" } },
        note = "2f-v1 only, every feasible action of the decision rule" },
      { key = "2f_3f", label = "2f + 3f", train = { grippers = { "2f-v1", "3f-v1", "3f-v2" } },
        note = "2f-v1, 3f-v1, 3f-v2" },
      { key = "all", label = "2f + 3f + 4f (all five)", train = {},
        note = "the five training grippers, the shipped model's recipe at the scaled budget" },
    },
  })
end
