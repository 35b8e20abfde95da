#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/io/atomic_file.h"
#include "core/objects/families.h"
#include "core/objects/mesh_export.h"
#include "core/objects/mesh_ops.h"
#include "core/objects/object.h"
#include "core/objects/rest_pose.h"
#include "tests/test_util.h"

namespace xg {

namespace {

void expect_load_error(const std::string& path, const std::string& needle,
                       const UserMeshOptions& options = {}) {
  try {
    load_object_mesh(path, options);
    ADD_FAILURE() << "no error, expected " << needle;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("load_object_mesh: ", 0), 0u) << msg;
  }
}

TriangleSoup box_soup(double sx, double sy, double sz) {
  ObjectSpec spec;
  spec.family = "box";
  spec.dims = {{"size_x_m", sx}, {"size_y_m", sy}, {"size_z_m", sz}};
  return make_object(spec).mesh();
}

}  // namespace

TEST(ObjectsUserMesh, ClosedMeshLoadsAsOneRecentredPartWithScale) {
  const auto dir = test::temp_dir();
  // A box written in millimetres, off-centre.
  TriangleSoup mm = box_soup(0.04, 0.03, 0.02);
  for (auto& v : mm.vertices) v = 1000 * v + Eigen::Vector3d(100, -50, 30);
  const std::string path = (dir / "brick.stl").string();
  write_mesh(path, mm);
  UserMeshOptions options;
  options.scale = 0.001;
  const Object o = load_object_mesh(path, options);
  EXPECT_EQ(o.name, "brick");
  EXPECT_EQ(o.family, "user_mesh");
  ASSERT_EQ(o.parts.size(), 1u);
  EXPECT_EQ(o.parts[0].shape, PartShape::Mesh);
  EXPECT_FALSE(o.parts[0].convex);
  EXPECT_EQ(o.triangle_count(), mm.triangle_count());
  const Bounds b = bounds(o.mesh());
  EXPECT_LT((b.extent() - Eigen::Vector3d(0.04, 0.03, 0.02)).norm(), 1e-6);
  EXPECT_NEAR(b.min.z(), 0, 1e-12);
  EXPECT_NEAR(o.com.x(), 0, 1e-12);
  EXPECT_NEAR(o.com.y(), 0, 1e-12);
  EXPECT_NEAR(o.com.z(), 0.01, 1e-6);
  EXPECT_NEAR(o.volume_m3, 0.04 * 0.03 * 0.02, 1e-9);
  // Without recentring the file's frame is kept.
  options.recentre = false;
  EXPECT_NEAR(bounds(load_object_mesh(path, options).mesh()).min.z(), 0.03, 1e-6);
}

TEST(ObjectsUserMesh, InsideOutMeshIsFlippedAndOpenMeshUsesItsHull) {
  const auto dir = test::temp_dir();
  const TriangleSoup box = box_soup(0.05, 0.04, 0.03);
  write_mesh((dir / "inverted.obj").string(), flipped(box));
  const Object inv = load_object_mesh((dir / "inverted.obj").string());
  EXPECT_GT(signed_volume(inv.parts[0].mesh), 0);
  EXPECT_NEAR(inv.volume_m3, 0.05 * 0.04 * 0.03, 1e-9);

  TriangleSoup open = box;
  open.vertices.resize(open.vertices.size() - 6);  // drop one side
  write_mesh((dir / "open.obj").string(), open);
  const Object o = load_object_mesh((dir / "open.obj").string());
  EXPECT_NEAR(o.volume_m3, 0.05 * 0.04 * 0.03, 1e-9);  // the hull's
  EXPECT_NEAR(o.com.z(), 0.015, 1e-9);
}

TEST(ObjectsUserMesh, RealGripperMeshLoadsAndRests) {
  const std::string path = test::shared_dir() + "/grippers-urdf/franka/meshes/collision/hand.stl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Object o = load_object_mesh(path);
  ASSERT_EQ(o.parts.size(), 1u);
  EXPECT_GT(o.volume_m3, 0);
  EXPECT_NEAR(bounds(o.mesh()).min.z(), 0, 1e-12);
  std::mt19937_64 rng(2);
  const auto pose = random_rest_pose(o, rng);
  double zmin = INFINITY;
  for (const auto& v : o.mesh().vertices) zmin = std::min(zmin, (pose * v).z());
  EXPECT_NEAR(zmin, 0, 1e-6);
}

TEST(ObjectsUserMesh, BadMeshesNameTheFile) {
  const auto dir = test::temp_dir();
  const std::string missing = (dir / "missing.stl").string();
  expect_load_error(missing, "'" + missing + "' does not exist");

  const std::string lines = (dir / "lines.obj").string();
  write_file_atomic(lines, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n");
  expect_load_error(lines, "'" + lines + "'");

  const std::string flat = (dir / "flat.obj").string();
  write_file_atomic(flat, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  expect_load_error(flat, "'" + flat + "' encloses no volume");

  const std::string nan = (dir / "nan.obj").string();
  write_file_atomic(nan,
                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  expect_load_error(nan, "'" + nan + "' has a non-finite vertex");

  const std::string empty = (dir / "empty.stl").string();
  write_file_atomic(empty, "");
  expect_load_error(empty, "'" + empty + "'");

  const std::string sliver = (dir / "sliver.obj").string();
  write_file_atomic(sliver, "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 1\nv 0 2 2\nf 1 2 3\nf 1 4 5\n");
  expect_load_error(sliver, "'" + sliver + "' has only zero-area triangles");

  const std::string good = (dir / "good.stl").string();
  write_mesh(good, box_soup(0.02, 0.02, 0.02));
  for (double s : {0.0, -1.0, std::nan("")}) {
    UserMeshOptions options;
    options.scale = s;
    expect_load_error(good, "scale ", options);
  }
  UserMeshOptions zero;
  zero.scale = 0;
  expect_load_error(good, "scale 0 for '" + good + "'", zero);
}

TEST(ObjectsUserMesh, NonFiniteVertexIsRejected) {
  TriangleSoup soup = box_soup(0.02, 0.02, 0.02);
  soup.vertices[4].y() = std::nan("");
  try {
    object_from_mesh(soup, "bad", "load_object_mesh: 'bad.obj'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("load_object_mesh: 'bad.obj' has a non-finite vertex"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(object_from_mesh(TriangleSoup{}, "e", "empty"), Error);
}

}  // namespace xg
