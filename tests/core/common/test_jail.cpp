#include "core/common/jail.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <thread>
#include <tuple>
#include <vector>

#include "core/common/error.h"
#include "core/gripper/mesh.h"
#include "tests/test_util.h"

namespace xg {

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// A binary PLY triangle whose third index is `bad` (assimp read it out of range and crashed).
std::string ply_with_index(int32_t bad, bool truncate = false) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 0.05f, 0, 0, 0, 0.05f, 0};
  std::string body(reinterpret_cast<const char*>(v), sizeof v);
  if (truncate) return s + body.substr(0, 10);
  const int32_t idx[3] = {0, 1, bad};
  body += char(3);
  body += std::string(reinterpret_cast<const char*>(idx), sizeof idx);
  return s + body;
}

}  // namespace

TEST(Jail, ReturnsTheChildsBytes) {
  std::string big(3 << 20, 'x');  // more than a pipe buffer
  big[12345] = 'y';
  EXPECT_EQ(run_jailed("t", [&] { return big; }), big);
  EXPECT_EQ(run_jailed("t", [] { return std::string(); }), "");
}

TEST(Jail, ChildErrorsCrashesAndHangsBecomeErrors) {
  std::string e = error_of([] { run_jailed("t", []() -> std::string { fail("parser: bad x"); }); });
  EXPECT_EQ(e, "parser: bad x");
  e = error_of([] {
    run_jailed("load_mesh: 'f.ply'", []() -> std::string {
      std::raise(SIGSEGV);
      return "";
    });
  });
  EXPECT_TRUE(contains(e, "load_mesh: 'f.ply'") && contains(e, "crashed") && contains(e, "11"))
      << e;
  JailOptions quick;
  quick.timeout_s = 0.5;
  e = error_of([&] {
    run_jailed(
        "slow",
        []() -> std::string {
          std::this_thread::sleep_for(std::chrono::seconds(30));
          return "";
        },
        quick);
  });
  EXPECT_TRUE(contains(e, "slow") && contains(e, "longer than 0.5 s")) << e;
  JailOptions small;
  small.extra_memory_mb = 64;
  e = error_of([&] {
    run_jailed(
        "greedy",
        []() -> std::string {
          std::vector<char> v(size_t(1) << 30, 1);  // 1 GB against a 64 MB allowance
          return std::string(1, v[12345]);
        },
        small);
  });
  EXPECT_TRUE(contains(e, "greedy") && (contains(e, "MB") || contains(e, "memory"))) << e;
}

TEST(Jail, HostileMeshFilesAreErrorsNotCrashes) {
  const auto dir = test::temp_dir();
  for (auto [name, bytes] :
       {std::pair<const char*, std::string>{"neg.ply", ply_with_index(-2000000000)},
        {"big.ply", ply_with_index(2000000000)},
        {"cut.ply", ply_with_index(0, true)}}) {
    write_bytes(dir / name, bytes);
    const std::string e = error_of([&] { load_mesh((dir / name).string()); });
    EXPECT_TRUE(contains(e, "load_mesh") && contains(e, name)) << name << ": " << e;
  }
  // A truncated ASCII PLY (assimp filled the missing faces in and loaded a different mesh).
  write_bytes(dir / "cut_ascii.ply",
              "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
              "property float z\nelement face 12\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n3 0 2 1\n");
  const std::string cut = error_of([&] { load_mesh((dir / "cut_ascii.ply").string()); });
  EXPECT_TRUE(contains(cut, "cut_ascii.ply") && contains(cut, "truncated") && contains(cut, "20"))
      << cut;
  // Damage assimp loaded as a different mesh: a PLY count past 2^32 (it wrapped to 8) or an unknown
  // format, a GLB whose header length is not the file's, an ASCII STL without 'endsolid', an OFF
  // face index past its vertices (assimp replaced it).
  const std::string wrapped_ply =
      "ply\nformat ascii 1.0\nelement vertex 4294967304\nproperty float x\n";
  for (auto [name, bytes, needle] :
       {std::tuple<const char*, std::string, const char*>{"wrap.ply", wrapped_ply, "more than its"},
        {"format.ply", "ply\nformat binary_middle_endian 1.0\n", "unknown format"},
        {"long.glb", std::string("glTF\2\0\0\0\xff\xff\0\0", 12) + std::string(20, ' '),
         "GLB header"},
        {"cut.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", "endsolid"},
        {"index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 50\n", "uses vertex 50"}}) {
    write_bytes(dir / name, bytes);
    const std::string e = error_of([&] { load_mesh((dir / name).string()); });
    EXPECT_TRUE(contains(e, name) && contains(e, needle)) << name << ": " << e;
  }
  // A good file still loads, through the child.
  write_bytes(dir / "ok.ply", ply_with_index(2));
  TriangleSoup soup = load_mesh((dir / "ok.ply").string());
  ASSERT_EQ(soup.triangle_count(), 1u);
  EXPECT_NEAR(soup.vertices[1].x() + soup.vertices[2].x(), 0.05, 1e-6);
}

}  // namespace xg
