// Lua type Object (a graspable object: procedural family or user mesh, with its convex parts)
// and module xg.object.
#include "core/objects/families.h"
#include "core/objects/mesh_export.h"
#include "core/objects/object.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"

namespace xg::lua {

namespace {

constexpr const char* kObjectType = "Object";

const Object& check_object(lua_State* L, int idx) {
  return check_type<const Object>(L, idx, kObjectType);
}

void push_object(lua_State* L, Object o) {
  push_type(L, kObjectType, std::make_shared<Object>(std::move(o)));
}

int w_Object_name(lua_State* L) {
  lua_pushstring(L, check_object(L, 1).name.c_str());
  return 1;
}
int w_Object_family(lua_State* L) {
  lua_pushstring(L, check_object(L, 1).family.c_str());
  return 1;
}
int w_Object_complex(lua_State* L) {
  lua_pushboolean(L, check_object(L, 1).complexity == Complexity::Complex);
  return 1;
}
int w_Object_parts(lua_State* L) {
  lua_pushinteger(L, lua_Integer(check_object(L, 1).parts.size()));
  return 1;
}
int w_Object_triangles(lua_State* L) {
  lua_pushinteger(L, lua_Integer(check_object(L, 1).triangle_count()));
  return 1;
}
int w_Object_volume_cm3(lua_State* L) {
  lua_pushnumber(L, check_object(L, 1).volume_m3 * 1e6);
  return 1;
}
int w_Object_size_mm(lua_State* L) {
  const Object& o = check_object(L, 1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& v : o.mesh().vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (int k = 0; k < 3; ++k) lua_pushnumber(L, (hi[k] - lo[k]) * 1000);
  return 3;
}
int w_Object_save(lua_State* L) {
  std::string path = check_path_arg(L, 2, true);
  const Object& o = check_object(L, 1);
  bool parts = opt_field_bool(L, 3, "parts", false);
  std::vector<std::string> files;
  catch_except(L, [&] {
    if (parts) {
      files = write_object_parts(path, o);
    } else {
      write_object_mesh(path, o);
      files = {path};
    }
    return 0;
  });
  lua_createtable(L, int(files.size()), 0);
  for (size_t k = 0; k < files.size(); ++k) {
    lua_pushstring(L, files[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

int w_object_load(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  UserMeshOptions o;
  o.scale = opt_field_number(L, 2, "scale", 1.0);
  Object obj;
  catch_except(L, [&] {
    obj = load_object_mesh(path, o);
    return 0;
  });
  push_object(L, std::move(obj));
  return 1;
}

int w_object_procedural(lua_State* L) {
  std::string family = check_string_arg(L, 1);
  const lua_Integer seed =
      opt_integer_in(L, 2, 0, "xg.object.procedural", "seed", 0, lua_Integer(1) << 53);
  Object obj;
  catch_except(L, [&] {
    obj = make_object(family, uint64_t(seed));
    return 0;
  });
  push_object(L, std::move(obj));
  return 1;
}

int w_object_sample(lua_State* L) {
  std::string split = check_string_arg(L, 1);
  const lua_Integer seed =
      opt_integer_in(L, 2, 0, "xg.object.sample", "seed", 0, lua_Integer(1) << 53);
  Object obj;
  catch_except(L, [&] {
    obj = make_object(sample_object(parse_split(split), uint64_t(seed)));
    return 0;
  });
  push_object(L, std::move(obj));
  return 1;
}

int w_object_families(lua_State* L) {
  const char* split = luaL_optstring(L, 1, nullptr);
  std::vector<std::string> names;
  catch_except(L, [&] {
    if (split)
      names = families(parse_split(split));
    else
      for (const auto& f : all_families()) names.push_back(f.name);
    return 0;
  });
  lua_createtable(L, int(names.size()), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    const FamilyInfo& f = family_info(names[k]);
    lua_createtable(L, 0, 3);
    lua_pushstring(L, f.name.c_str());
    lua_setfield(L, -2, "name");
    lua_pushboolean(L, f.complexity == Complexity::Complex);
    lua_setfield(L, -2, "complex");
    lua_pushboolean(L, f.test_only);
    lua_setfield(L, -2, "test_only");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

const Function methods[] = {
    {"name", w_Object_name, "object:name() -> string\nThe object's name."},
    {"family", w_Object_family,
     "object:family() -> string\nIts procedural family (e.g. \"box\"); \"user_mesh\" for a loaded "
     "mesh."},
    {"complex", w_Object_complex,
     "object:complex() -> boolean\nWhether its family counts as complex (not simple)."},
    {"parts", w_Object_parts, "object:parts() -> integer\nThe number of convex parts."},
    {"triangles", w_Object_triangles,
     "object:triangles() -> integer\nThe triangles of the merged mesh."},
    {"volume_cm3", w_Object_volume_cm3, "object:volume_cm3() -> number\nThe volume in cm^3."},
    {"size_mm", w_Object_size_mm,
     "object:size_mm() -> x, y, z\nThe bounding box's extent in mm (z up, base at z = 0)."},
    {"save", w_Object_save,
     "object:save(path [, {parts = false}]) -> {paths}\n"
     "Writes the mesh as OBJ or binary STL (by extension); with parts, one file per convex part "
     "(<stem>_part<k>.<ext>, k from 0) for physics. Returns the files written."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_object_load,
     "xg.object.load(path [, {scale = 1}]) -> Object\n"
     "A user mesh (any format assimp reads), scale converting file units to metres. Error naming "
     "the file when it is unreadable, empty, non-finite or encloses no volume."},
    {"procedural", w_object_procedural,
     "xg.object.procedural(family [, seed = 0]) -> Object\n"
     "An object of a procedural family with dimensions drawn from seed; error for an unknown "
     "family (xg.object.families() lists them)."},
    {"sample", w_object_sample,
     "xg.object.sample(split [, seed = 0]) -> Object\n"
     "The object the dataset draws for split (\"train\" or \"test\") and seed."},
    {"families", w_object_families,
     "xg.object.families([split]) -> {{name =, complex =, test_only =}, ...}\n"
     "The procedural families, or those a split draws from (\"test\" includes the held-out, "
     "test-only ones)."},
    {nullptr, nullptr, nullptr}};

}  // namespace

const Object* test_object(lua_State* L, int idx) {
  return test_type<const Object>(L, idx, kObjectType);
}

void open_object(lua_State* L) {
  register_type(L, kObjectType, methods,
                "A graspable object (procedural family or user mesh) with its convex parts.");
  register_module(L, "object", functions, "Procedural object families and user meshes.");
}

}  // namespace xg::lua
