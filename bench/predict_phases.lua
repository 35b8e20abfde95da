-- The steps of `xgrasp predict --scene F --gripper wsg50 --out O`, each timed inside the process:
--   xgrasp run bench/predict_phases.lua F O [RUNTIME]   (docs/results/robot-loop/README.md;
--   RUNTIME as predict's --runtime, default auto as predict's)
local t0 = xg.time.now()
local last, rows = t0, {}
local function mark(what) local n = xg.time.now(); rows[#rows + 1] = { what, 1000 * (n - last) }; last = n end
local cli = require("cli"); local inputs = require("inputs"); local predictors = require("predictors")
mark("Lua modules (cli, inputs, predictors)")
local p = predictors.load({ runtime = arg[3] }, "auto")
mark("scene network (" .. p:runtime() .. "): its plugin + model file")
local s = xg.scene.load(arg[1])
mark("scene folder read (codecs plugin + 4 images)")
local g = xg.gripper.load("wsg50")
mark("gripper spec")
local a = g:atlas({ res_mm = p:mm_per_px() })
mark("atlas (from the cache)")
local _ = (s:max_height_mm() or 0) > 2
p:predict(s, a, predictors.options({}, { top_k = 1 }))
mark("warm-up prediction (first call)")
local gr, heat = p:predict(s, a, predictors.options({}, { top_k = 5 }))
mark("the prediction (grasp.json's timing)")
require("calibration").load(predictors.model_dir("search"))
mark("calibration")
xg.fs.mkdir(arg[2]); s:save(arg[2] .. "/scene")
mark("scene/ written")
xg.viz.grasp_overlay(s, a, gr, heat, { caption = "x" }):save(arg[2] .. "/overlay.png")
mark("overlay drawn and written")
xg.json.write(arg[2] .. "/grasp.json", gr)
mark("grasp.json written")
for _, r in ipairs(rows) do print(("| %s | %.1f ms |"):format(r[1], r[2])) end
print(("| in the script | %.1f ms |"):format(1000 * (xg.time.now() - t0)))
