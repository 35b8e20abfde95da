#pragma once
// The options every trainer binding shares (xg.model.train, xg.grconvnet.train,
// xg.predictor.train), read once for all three from the option table at `idx`:
//   data = DIR (read), out = DIR (written; both required, both through the sandbox's gate),
//   epochs, batch (the trainers that have one), lr, val_fraction, seed, threads, resume,
//   max_scenes.
// A trainer also writes its checkpoint beside the model folder, out .. ".checkpoint" (through
// out .. ".checkpoint.part"); both go through the same gate before any work, so a sandboxed
// script whose out is the sandbox's folder itself is refused with the checkpoint's path named.
// Absent fields keep the defaults of the options struct; errors name `who`.
#include <lua.hpp>

#include "scripting/runtime.h"

namespace xg::lua {

template <class TrainerOptions>
void read_trainer_options(lua_State* L, int idx, const char* who, TrainerOptions& o) {
  check_table_arg(L, idx);
  o.data_dir = opt_path_field(L, idx, "data", false);
  o.out_dir = opt_path_field(L, idx, "out", true);
  if (o.data_dir.empty() || o.out_dir.empty())
    raise_error(L, "%s: 'data' and 'out' are required", who);
  check_path_allowed(L, o.out_dir + ".checkpoint", true);
  check_path_allowed(L, o.out_dir + ".checkpoint.part", true);
  o.epochs = opt_field_int(L, idx, "epochs", o.epochs);
  if constexpr (requires { o.batch; }) o.batch = opt_field_int(L, idx, "batch", o.batch);
  o.learning_rate = opt_field_number(L, idx, "lr", o.learning_rate);
  o.val_fraction = opt_field_number(L, idx, "val_fraction", o.val_fraction);
  o.seed = opt_field_seed(L, idx, "seed");
  o.threads = opt_field_int(L, idx, "threads", o.threads);
  o.resume = opt_field_bool(L, idx, "resume", o.resume);
  o.max_scenes = opt_field_int(L, idx, "max_scenes", o.max_scenes);
}

}  // namespace xg::lua
