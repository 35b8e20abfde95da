// The parts of xg.predictor that need LibTorch, in the model plugin: the predictors made in
// LibTorch (for xg.predictor.load, wrap_Predictor.cpp, through xgrasp_torch_predictor), and
// xg.predictor.meta, train, train_ranks and write_inference, added to the module.
#include <cstring>
#include <memory>
#include <string>

#include <unistd.h>

#include "core/common/error.h"
#include "core/common/local_ranks.h"
#include "core/model/predictor.h"
#include "core/model/scene_net.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/state.h"
#include "scripting/trainer_options.h"

// The predictor of `method` ("search" on LibTorch, or "awp") for the model in `dir`, into *out;
// 0, or 1 with the error in `why`.
extern "C" __attribute__((visibility("default"))) int xgrasp_torch_predictor(
    const char* method, const char* dir, std::shared_ptr<xg::Predictor>* out, char* why,
    size_t why_size) {
  try {
    const std::string m = method;
    *out = m == "search" ? xg::make_search_predictor(xg::SceneNet::load(dir))
                         : xg::make_awp_predictor(xg::GraspModel::load(dir));
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(why, why_size, "%s", e.what());
    return 1;
  }
}

namespace xg::lua {

namespace {

int w_predictor_meta(lua_State* L) {
  const std::string dir = check_path_arg(L, 1, false);
  SceneNetMeta m;
  int64_t params = 0;
  catch_except(L, [&] {
    SceneNet n = SceneNet::load(dir);
    m = n.meta();
    params = n.parameter_count();
    return 0;
  });
  lua_newtable(L);
  lua_pushstring(L, kSceneNetKind);
  lua_setfield(L, -2, "kind");
  set_int(L, "version", m.version);
  set_number(L, "mm_per_px", m.m_per_px * 1000);
  set_int(L, "scene_px", m.scene_px);
  set_number(L, "camera_views", m.camera_views);
  set_int(L, "seed", int64_t(m.seed));
  set_int(L, "parameters", params);
  lua_pushstring(L, m.notes.c_str());
  lua_setfield(L, -2, "notes");
  lua_createtable(L, int(m.training_grippers.size()), 0);
  for (size_t k = 0; k < m.training_grippers.size(); ++k) {
    lua_pushstring(L, m.training_grippers[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "training_grippers");
  return 1;
}

void push_epoch(lua_State* L, const SceneNetEpochStats& e) {
  lua_newtable(L);
  set_int(L, "epoch", e.epoch);
  set_number(L, "train", e.train);
  set_number(L, "val", e.val);
  set_number(L, "iou_canonical", e.iou_canonical);
  set_number(L, "iou_camera", e.iou_camera);
  set_number(L, "seconds", e.seconds);
  set_int(L, "steps", e.steps);
  set_number(L, "all_reduce_seconds", e.all_reduce_seconds);
  set_int(L, "rank", e.rank);
  set_int(L, "world_size", e.world_size);
}

int w_predictor_train(lua_State* L) {
  const char* who = "xg.predictor.train";
  SceneNetTrainOptions o;
  read_trainer_options(L, 1, who, o);
  o.camera_views = opt_field_number(L, 1, "camera_views", o.camera_views);
  o.colour_dropout = opt_field_number(L, 1, "colour_dropout", o.colour_dropout);
  o.colour_jitter = opt_field_number(L, 1, "colour_jitter", o.colour_jitter);
  o.micro_batch = opt_field_int(L, 1, "micro_batch", 0);
  o.rank_timeout_s = opt_field_number(L, 1, "rank_timeout", o.rank_timeout_s);
  // Data-parallel when the launcher set torchrun's variables (WORLD_SIZE, RANK, MASTER_ADDR, ...).
  if (opt_field_bool(L, 1, "distributed", true)) {
    catch_except(L, [&] {
      o.ranks = ranks_from_environment();
      return 0;
    });
  }
  return run_trainer(
      L, who,
      [&](int progress_ref, const auto& on_epoch) {
        o.on_step = [&, progress_ref](const SceneNetTrainProgress& pr) {
          call_back(L, progress_ref, who, [&] {
            push_progress(L, pr);
            set_number(L, "loss", pr.loss);
          });
        };
        return train_scene_net(o, on_epoch);
      },
      [](lua_State* L, const SceneNetEpochStats& e) { push_epoch(L, e); });
}

// xg.predictor.train_ranks(n, args) -> exit code, summary, port
int w_predictor_train_ranks(lua_State* L) {
  const int n = check_int_arg(L, 1, "xg.predictor.train_ranks", "ranks", 2, 256);
  check_table_arg(L, 2);
  if (!may_start_processes(L))
    return raise_error(L,
                       "xg.predictor.train_ranks: a sandboxed script may not start processes; "
                       "pass --allow-exec");
  // Always `xgrasp <the same global flags> train ARGS`: the children get this process's
  // restrictions (--sandbox, --timeout) and nothing else; train's own options follow the command.
  std::vector<std::string> args = global_flags();
  args.push_back("train");
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, 2)); ++k) {
    lua_rawgeti(L, 2, k);
    if (!lua_isstring(L, -1))
      return raise_error(L, "xg.predictor.train_ranks: args[%d] must be a string", int(k));
    args.emplace_back(lua_tostring(L, -1));
    lua_pop(L, 1);
  }
  char exe[4096];
  const ssize_t len = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len <= 0) return raise_error(L, "xg.predictor.train_ranks: cannot find this executable");
  exe[len] = 0;
  LocalRanksReport r;
  catch_except(L, [&] {
    r = run_local_ranks(exe, args, n);
    return 0;
  });
  lua_pushinteger(L, r.exit_code);
  lua_pushstring(L, r.summary.c_str());
  lua_pushinteger(L, r.port);
  return 3;
}

int w_predictor_write_inference(lua_State* L) {
  const std::string dir = check_path_arg(L, 1, true);
  catch_except(L, [&] {
    SceneNet::write_inference(dir);
    return 0;
  });
  return 0;
}

const Function functions[] = {
    {"meta", w_predictor_meta,
     "xg.predictor.meta(dir) -> table\nA scene network folder's metadata: {kind, version, "
     "mm_per_px, scene_px, camera_views, seed, parameters, notes, training_grippers}."},
    {"train_ranks", w_predictor_train_ranks,
     "xg.predictor.train_ranks(n, args) -> exit_code, summary, port\n"
     "Runs `xgrasp train ARGS` as n local ranks (2..256) of one data-parallel run, with the "
     "global flags of this process and torchrun's variables (RANK, WORLD_SIZE, LOCAL_RANK, "
     "MASTER_ADDR = 127.0.0.1, MASTER_PORT = a free port); waits for all. exit_code is 0 when "
     "every rank exited 0; summary names the ranks that did not."},
    {"train", w_predictor_train,
     "xg.predictor.train{data = DIR, out = DIR, epochs = 8, batch = 4, lr = 2e-3, "
     "val_fraction = 0.1, camera_views = 0.5, seed = 0, threads = 1, resume = false, "
     "max_scenes = -1, micro_batch = 0, distributed = true, rank_timeout = 30, progress = "
     "function(p), epoch = function(e)} -> {epochs}\n"
     "Trains the search predictor's scene network (occupancy, separation, prior) on a dataset; "
     "camera_views is the share of training scenes seen as their camera view. A checkpoint is "
     "written every epoch to out.checkpoint (resume continues from it). micro_batch splits each "
     "batch into batch / micro_batch forward and backward passes. With distributed and torchrun's "
     "variables set (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT) this process is one rank of a "
     "data-parallel run over Gloo: the micro-batches are dealt out to the ranks, rank 0 writes "
     "the files and alone calls progress and epoch (docs/cluster.md). epoch and the result get "
     "{epoch, train, val, iou_canonical, iou_camera, seconds, steps, all_reduce_seconds, rank, "
     "world_size}."},
    {"write_inference", w_predictor_write_inference,
     "xg.predictor.write_inference(dir)\n"
     "Adds DIR/inference.bin (the scene network's folded weights, which runtime = 'opencv' reads "
     "without LibTorch) and its entry in DIR/model.json to a scene network folder saved without "
     "them; every saved scene network has them. Error naming the file for a bad folder."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_predictor_torch(lua_State* L) {
  extend_module(L, "predictor", functions);
}

}  // namespace xg::lua
