-- The search on real frames, the 224 px square against the auto workspace, judged by the rule
-- against each frame's own masks as `eval --real` judges (docs/guide-your-camera.md):
--   xgrasp run scripts/eval/real_workspace.lua ../shared/real
local real = require("real_frames")
local predictors = require("predictors")
local p = predictors.load({})
local grippers = { "wsg50", "franka", "robotiq_3f", "barrett", "kinova_kg3", "delto_dg3f", "dh3" }
for _, mode in ipairs({ "square", "auto" }) do
  local pass, n = 0, 0
  for _, dir in ipairs(real.dirs(arg[1], "x")) do
    local f = real.files(dir, "x")
    local labels = xg.cloud.frame_labels({ depth = f.depth, camera = f.camera, rgb = f.rgb,
      background_depth = f.background_depth, background_rgb = f.background_rgb })
    local v = { rgb = f.rgb, depth = f.depth, camera = f.camera, labels = labels, name = f.name }
    if mode == "auto" then v.workspace = "auto" else v.size_px = 224 end
    local scene = xg.scene.from_rgbd(v)
    local line = {}
    for _, gname in ipairs(grippers) do
      local atlas = xg.gripper.load(gname):atlas{}
      local g = p:predict(scene, atlas, predictors.options({}, { top_k = 1 }))
      local ok = false
      if g.feasible then
        ok = xg.label.rule(atlas):check(scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index).passes
      end
      n = n + 1
      if ok then pass = pass + 1 end
      line[#line + 1] = (ok and "P" or ".") .. string.format("(%s,%.1f)", g.point_px and (g.point_px[1]..","..g.point_px[2]) or "-", g.segment_height_mm or -1)
    end
    print(mode, f.name, scene:width() .. "x" .. scene:height(), table.concat(line))
  end
  print(mode, ("%d of %d"):format(pass, n))
end
