-- Table 6 (the paper's AWP loss ablation).
local ablation = require("ablation")

return function(argv)
  ablation.run(argv, {
    number = 6,
    title = "AWP loss (rule success %, novel grippers)",
    what = "AWP loss",
    column = "AWP loss",
    summary = "The paper's Table 6: the AWP trained by MSE regression of the quality q, by a pairwise\n" ..
      "contrastive loss, by the triplet loss with the quality-aware anchor, and (the aligned AWP) by the\n" ..
      "listwise softmax over all 864 actions.",
    rows = {
      { key = "regression", label = "MSE regression of q", train = { awp_loss = "regression" },
        note = "q predicted as 1 - |e - c|^2 / 4 (c the prototype), MSE against the label's q for anchor, positive and negative" },
      { key = "contrastive", label = "pairwise contrastive", train = { awp_loss = "contrastive" },
        note = "feasible pairs pulled together, infeasible ones pushed beyond the margin, with the anchor and with the prototype" },
      { key = "triplet", label = "triplet, quality-aware anchor", train = { awp_loss = "triplet" },
        note = "anchor = the best-quality feasible action (the recipe of the AWP on crops; for the aligned AWP 8 triplets drawn from the 864 actions at each point)" },
      { key = "listwise", label = "listwise softmax over the 864 actions", train = {}, only = "aligned",
        note = "the aligned AWP's recipe: the softmax over all 864 distances to the prototype, its mass on the feasible actions and a quality-weighted cross-entropy" },
    },
  })
end
