-- Table 6 (the paper's AWP loss ablation).
local ablation = require("ablation")

return function(argv)
  ablation.run(argv, {
    number = 6,
    title = "AWP loss (rule success %, novel grippers)",
    what = "AWP loss",
    column = "AWP loss",
    summary = "The paper's Table 6: the AWP trained by MSE regression of the quality q, by a pairwise\n" ..
      "contrastive loss, and by the triplet loss with the quality-aware anchor.",
    rows = {
      { key = "regression", label = "MSE regression of q", train = { awp_loss = "regression" },
        note = "q predicted as 1 - |e - c|^2 / 4 (c the prototype), MSE against the label's q for anchor, positive and negative" },
      { key = "contrastive", label = "pairwise contrastive", train = { awp_loss = "contrastive" },
        note = "feasible pairs pulled together, infeasible ones pushed beyond the margin, with the anchor and with the prototype" },
      { key = "triplet", label = "triplet, quality-aware anchor", train = {},
        note = "anchor = the best-quality feasible action (the shipped recipe)" },
    },
  })
end
