#pragma once
// The registry of xg modules: open_xg creates the global table `xg` with one submodule per area
// (xg.gripper, xg.atlas, xg.image, xg.time) and registers every userdata type.
#include <lua.hpp>

#include <memory>
#include <string>
#include <vector>

namespace xg {
class Gripper;
}

namespace xg::lua {

void open_xg(lua_State* L);

// Per-type registration, one wrap_<Type>.cpp each.
void open_gripper(lua_State* L);    // xg.gripper, type Gripper
void open_atlas(lua_State* L);      // xg.atlas, type Atlas
void open_image(lua_State* L);      // xg.image, type Image
void open_fs(lua_State* L);         // xg.fs (module only)
void open_scene(lua_State* L);      // xg.scene, type Scene
void open_dataset(lua_State* L);    // xg.dataset, xg.label, types Dataset and RuleAtlas
void open_viz(lua_State* L);        // xg.viz (module only)
void add_viz_tsne(lua_State* L);    // xg.viz.tsne, scatter, action_labels (wrap_viz_tsne.cpp)
void open_object(lua_State* L);     // xg.object, type Object
void open_tensor(lua_State* L);     // type Tensor (wrap_Tensor.cpp)
void open_cloud(lua_State* L);      // xg.cloud, type Cloud; xg.scene.from_rgbd/jacquard/cornell
void open_model(lua_State* L);      // xg.model, types Model and Tensor
void open_grconvnet(lua_State* L);  // xg.grconvnet, type GrConvNet (wrap_GrConvNet.cpp)
void open_predictor(lua_State* L);  // xg.predictor, types Predictor and SceneAnalysis
void open_predictor_torch(lua_State* L);  // xg.predictor.meta, train, train_ranks, write_inference
void open_window(lua_State* L);           // xg.window (module only)
void open_json(lua_State* L);             // xg.json (module only)
void open_sim(lua_State* L);              // xg.sim, type SimWorld (physics trials, wrap_Sim.cpp)

// Loads every plugin module (xg.model, xg.sim, xg.cloud, ...) now rather than on first use: for
// the binding docs, which list them all. Throws xg::Error naming a plugin that cannot be loaded.
void load_all_plugins(lua_State* L);
// A stub at `idx` standing for a plugin's function in a module of the base (xg.predictor.meta
// before the model plugin loads) is replaced there by the real function, its plugin loaded: so
// the docs and help() of a function taken before the load find it. Other values stay.
void resolve_lazy_stub(lua_State* L, int idx);

// The flags given before the command (--sandbox, --out, --timeout, ...): a command that starts
// copies of itself (`xgrasp train --ranks N`) starts them with the same restrictions. Set by main.
void set_global_flags(std::vector<std::string> flags);
const std::vector<std::string>& global_flags();

// The xgrasp home (folder with scripts/ and assets/): xg.home when set, else the source tree.
std::string home_dir(lua_State* L);
// Loads a gripper (NAME or PATH) for a binding: checked as xg.gripper.load checks it, strict when
// xg.gripper.set_strict(true) was called (`--strict`), each warning printed once to stderr.
std::shared_ptr<const Gripper> load_gripper_checked(lua_State* L, const std::string& name_or_path);

}  // namespace xg::lua
