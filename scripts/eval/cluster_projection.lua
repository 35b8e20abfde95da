-- The planning table of docs/cluster.md: projected data-parallel throughput of the scene network
-- (xgrasp train --arch scene) for 8, 32 and 128 CPU ranks, from figures measured on one machine
-- and an α-β model of ring all-reduce.
--   xgrasp run scripts/eval/cluster_projection.lua [MICRO_MS] [ALPHA_US] [LINK_GBPS] [PARAMS] [EPOCHS]
-- MICRO_MS:  one micro-batch (2 scenes) forward + backward on one core, ms (measured: train --arch
--            scene --micro-batch 2 --threads 1, epoch seconds / micro-batches)
-- ALPHA_US:  per-message cost of one ring step, µs (measured: xg_bench_allreduce, small buffers)
-- LINK_GBPS: link bandwidth in Gbit/s (10 GbE: 10; the model takes 90 % of it)
-- PARAMS:    float32 parameters all-reduced per step (230675 for the shipped scene network)
-- EPOCHS:    passes over the data the recipe makes (the scene network's default: 8)
local micro_ms = tonumber(arg and arg[1]) or 55.5
local alpha_us = tonumber(arg and arg[2]) or 250
local link_gbps = tonumber(arg and arg[3]) or 10
local params = tonumber(arg and arg[4]) or 230675
local epochs = tonumber(arg and arg[5]) or 8

local bytes = 4 * params
local beta = 1 / (0.9 * link_gbps * 1e9 / 8)  -- seconds per byte

-- Ring all-reduce: 2 (p - 1) steps, each moving n / p bytes per rank.
local function all_reduce_s(p)
  if p == 1 then return 0 end
  return 2 * (p - 1) * alpha_us * 1e-6 + 2 * (p - 1) / p * bytes * beta
end

print(("inputs: micro-batch %.1f ms (2 scenes), alpha %.0f us, %.0f Gbit/s link (90 %% used), %d parameters "
  .. "(%.2f MB), %d epochs"):format(micro_ms, alpha_us, link_gbps, params, bytes / 1e6, epochs))
print(("%6s %10s %10s %12s %10s %12s %16s"):format("ranks", "micro/rank", "batch", "all-reduce", "step",
  "scenes/s", "dataset in 2 h"))
for _, k in ipairs({ 1, 4 }) do
  for _, p in ipairs({ 8, 32, 128 }) do
    local t_ar = all_reduce_s(p)
    local step = k * micro_ms * 1e-3 + t_ar
    local batch = 2 * k * p
    local rate = batch / step
    print(("%6d %10d %10d %9.1f ms %7.1f ms %12.0f %16.0f"):format(p, k, batch, t_ar * 1e3, step * 1e3, rate,
      rate * 7200 / epochs))
  end
end
