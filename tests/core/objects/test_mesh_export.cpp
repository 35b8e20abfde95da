#include "core/objects/mesh_export.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/common/error.h"
#include "core/io/atomic_file.h"
#include "core/objects/families.h"
#include "core/objects/mesh_ops.h"
#include "tests/test_util.h"

namespace xg {

namespace {

void expect_same_box(const TriangleSoup& a, const TriangleSoup& b, double tol) {
  const Bounds ba = bounds(a), bb = bounds(b);
  EXPECT_LT((ba.min - bb.min).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((ba.max - bb.max).cwiseAbs().maxCoeff(), tol);
}

}  // namespace

TEST(MeshExport, ObjAndStlRoundTripThroughLoadMesh) {
  const auto dir = test::temp_dir();
  for (const char* family : {"box", "sphere", "mug", "star", "bottle"}) {
    SCOPED_TRACE(family);
    const Object o = make_object(family, 4);
    const TriangleSoup merged = o.mesh();
    for (const char* ext : {".obj", ".stl"}) {
      const std::string path = (dir / (std::string(family) + ext)).string();
      write_object_mesh(path, o);
      const TriangleSoup back = load_mesh(path);
      EXPECT_EQ(back.triangle_count(), o.triangle_count()) << ext;
      expect_same_box(back, merged, 1e-6);
      // Per-part files.
      const auto files = write_object_parts(path, o);
      ASSERT_EQ(files.size(), o.parts.size());
      for (size_t k = 0; k < files.size(); ++k) {
        EXPECT_EQ(std::filesystem::path(files[k]).filename().string(),
                  std::string(family) + "_part" + std::to_string(k) + ext);
        const TriangleSoup part = load_mesh(files[k]);
        EXPECT_EQ(part.triangle_count(), o.parts[k].mesh.triangle_count());
        expect_same_box(part, o.parts[k].mesh, 1e-6);
        // A part read back is still a closed outward mesh.
        EXPECT_GT(signed_volume(part), 0);
      }
    }
  }
  // Atomic writes leave no temporary files behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(MeshExport, StlLayoutAndDeterministicBytes) {
  const Object o = make_object("cylinder", 1);
  const std::string stl = to_stl_binary(o.mesh(), "solid-looking header");
  EXPECT_EQ(stl.size(), 84 + 50 * o.triangle_count());
  EXPECT_NE(stl.substr(0, 5), "solid");
  const uint32_t n = static_cast<uint8_t>(stl[80]) | static_cast<uint8_t>(stl[81]) << 8 |
                     static_cast<uint8_t>(stl[82]) << 16 |
                     static_cast<uint32_t>(static_cast<uint8_t>(stl[83])) << 24;
  EXPECT_EQ(n, o.triangle_count());
  EXPECT_EQ(stl, to_stl_binary(make_object("cylinder", 1).mesh(), "solid-looking header"));
  const auto dir = test::temp_dir();
  const std::string path = (dir / "c.stl").string();
  write_mesh(path, o.mesh());
  EXPECT_EQ(read_file(path, "test"), to_stl_binary(o.mesh(), "c"));
}

TEST(MeshExport, ObjWeldsVerticesAndNamesParts) {
  const Object o = make_object("l_shape", 2);
  const std::string obj = to_obj(o);
  EXPECT_NE(obj.find("o part0_box\n"), std::string::npos);
  EXPECT_NE(obj.find("o part1_box\n"), std::string::npos);
  size_t v = 0, f = 0;
  for (size_t i = 0; i < obj.size(); ++i)
    if (i == 0 || obj[i - 1] == '\n')
      v += obj.compare(i, 2, "v ") == 0, f += obj.compare(i, 2, "f ") == 0;
  EXPECT_EQ(v, 16u);  // 8 corners per box
  EXPECT_EQ(f, 24u);
}

TEST(MeshExport, BadPathsAndMeshesAreClearErrors) {
  const auto dir = test::temp_dir();
  const Object o = make_object("box", 0);
  try {
    write_object_mesh((dir / "x.ply").string(), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.ply' has extension '.ply'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(write_mesh((dir / "empty.obj").string(), TriangleSoup{}), Error);
  EXPECT_THROW(write_mesh((dir / "no-such-dir" / "a.obj").string(), o.mesh()), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "empty.obj"));
  EXPECT_EQ(mesh_format_for("A.STL"), MeshFormat::StlBinary);
}

}  // namespace xg
