#pragma once
// Grippers from files (xg_gripper_loader: core and Lua only, used by the scripting state and the
// C++ API alike). A gripper file is Lua returning a table: a spec (docs/gripper-spec.md) or, when
// it has a `urdf` field, a URDF sidecar (docs/gripper-urdf.md). Files are evaluated in a fresh,
// empty Lua state (math, string and table only; no I/O), with an instruction, time and memory
// budget (lua_limits.h), so a gripper file can neither touch the system nor hang.
#include <string>
#include <vector>

#include "core/gripper/gripper.h"
#include "core/gripper/spec.h"
#include "core/gripper/urdf_gripper.h"

struct lua_State;

namespace xg::lua {

// Reads a spec file; throws xg::Error "gripper spec 'PATH': FIELD ..." on any problem.
GripperSpec read_gripper_spec(const std::string& path);
// Reads a URDF sidecar; the `urdf` path is resolved relative to the sidecar's folder.
UrdfSidecar read_urdf_sidecar(const std::string& path);

// NAME (a shipped gripper: <home>/assets/grippers/NAME.lua, then .../urdf/NAME.lua) or PATH to a
// .lua file -> the file's path. Throws listing the shipped names when NAME is unknown.
std::string resolve_gripper_file(const std::string& name_or_path, const std::string& home);
struct GripperLoadOptions {
  bool check = true;    // run check_gripper (core/gripper/check.h): errors refuse the gripper
  bool strict = false;  // warnings refuse it too
};
// Loads a spec or URDF gripper from NAME or PATH and checks it; the check's warnings (each
// "WHERE: FIELD: MESSAGE") are appended to `warnings` when given.
GripperPtr load_gripper(const std::string& name_or_path, const std::string& home,
                        const GripperLoadOptions& options = {},
                        std::vector<std::string>* warnings = nullptr);
// Evaluates a gripper file (sandboxed, as loading does) and pushes a copy of the table it returns
// onto `to` (numbers, strings, booleans and tables only): a spec to edit and write back, e.g. for
// a design sweep. Throws naming the file.
void push_gripper_file_table(const std::string& file, lua_State* to);
// Names of the shipped grippers: specs, then URDF sidecars.
std::vector<std::string> shipped_grippers(const std::string& home, bool include_urdf = true);

}  // namespace xg::lua
