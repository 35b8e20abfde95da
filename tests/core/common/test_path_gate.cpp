#include "core/common/path_gate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "core/common/error.h"
#include "core/io/atomic_file.h"

namespace fs = std::filesystem;

namespace xg {
namespace {

// A fresh folder with an "inside" and an "outside" part; removed afterwards.
class PathGateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "xg_gate_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    ASSERT_TRUE(real_path(pattern, &root));
    fs::create_directories(root / "in");
    fs::create_directories(root / "out");
    std::ofstream(root / "out" / "secret.txt") << "secret";
  }
  void TearDown() override {
    set_path_policy(nullptr);
    fs::remove_all(root);
  }
  fs::path resolved(const fs::path& p) {
    fs::path r;
    EXPECT_TRUE(real_path(p.string(), &r)) << p;
    return r;
  }
  fs::path root;
};

// Allows only paths below `allowed`.
struct Below : PathPolicy {
  explicit Below(fs::path dir) : allowed(std::move(dir)) {}
  std::string denial(std::string_view path, FileAccess) const override {
    fs::path r;
    if (real_path(path, &r) && path_is_under(r, allowed)) return {};
    return "denied '" + std::string(path) + "'";
  }
  fs::path allowed;
};

TEST_F(PathGateTest, RealPathFoldsDotsAndKeepsMissingParts) {
  EXPECT_EQ(resolved(root / "in" / "." / ".." / "in" / "a" / "b.txt"), root / "in" / "a" / "b.txt");
  fs::path r;
  EXPECT_FALSE(real_path("", &r));
  EXPECT_FALSE(real_path(std::string("a\0b", 3), &r));
}

TEST_F(PathGateTest, RealPathFollowsLinksDanglingOnesToo) {
  fs::create_symlink(root / "out" / "secret.txt", root / "in" / "file-link");
  fs::create_symlink(root / "out" / "not-yet.txt", root / "in" / "dangling");
  fs::create_symlink("../out", root / "in" / "relative-dir-link");
  fs::create_symlink(root / "in" / "dangling", root / "in" / "chain");
  EXPECT_EQ(resolved(root / "in" / "file-link"), root / "out" / "secret.txt");
  EXPECT_EQ(resolved(root / "in" / "dangling"), root / "out" / "not-yet.txt");
  EXPECT_EQ(resolved(root / "in" / "relative-dir-link" / "new" / "x.png"),
            root / "out" / "new" / "x.png");
  EXPECT_EQ(resolved(root / "in" / "chain"), root / "out" / "not-yet.txt");
  // ".." after a link applies to where the link leads, as the kernel does it
  EXPECT_EQ(resolved(root / "in" / "relative-dir-link" / ".." / "in"), root / "in");
}

TEST_F(PathGateTest, RealPathRefusesLinkLoops) {
  fs::create_symlink(root / "in" / "b", root / "in" / "a");
  fs::create_symlink(root / "in" / "a", root / "in" / "b");
  fs::path r;
  EXPECT_FALSE(real_path((root / "in" / "a").string(), &r));
}

TEST(PathIsUnder, ComparesWholeComponents) {
  EXPECT_TRUE(path_is_under("/a/b/c", "/a/b"));
  EXPECT_TRUE(path_is_under("/a/b", "/a/b"));
  EXPECT_TRUE(path_is_under("/a/b", "/a/b/"));
  EXPECT_FALSE(path_is_under("/a/bc", "/a/b"));
  EXPECT_FALSE(path_is_under("/a", "/a/b"));
}

TEST(SafeFileName, NeverLeavesItsFolder) {
  EXPECT_EQ(safe_file_name("robotiq_2f-85.v1"), "robotiq_2f-85.v1");
  EXPECT_EQ(safe_file_name("../outside/pwned"), "_._outside_pwned");
  EXPECT_EQ(safe_file_name(".."), "_.");
  EXPECT_EQ(safe_file_name("."), "_");
  EXPECT_EQ(safe_file_name(""), "_");
  EXPECT_EQ(safe_file_name("/etc/passwd"), "_etc_passwd");
  EXPECT_EQ(safe_file_name(std::string("a\0b", 3)), "a_b");
  EXPECT_EQ(safe_file_name(std::string(500, 'x')).size(), 128u);
  EXPECT_EQ(safe_file_name("Kinova Gen3 \xc3\xa9"), "Kinova_Gen3___");
}

TEST_F(PathGateTest, TheInstalledPolicyGatesReadsAndWrites) {
  Below policy(root / "in");
  EXPECT_EQ(set_path_policy(&policy), nullptr);
  EXPECT_EQ(path_policy(), &policy);
  write_file_atomic((root / "in" / "ok.txt").string(), "ok");
  EXPECT_EQ(read_file((root / "in" / "ok.txt").string(), "test"), "ok");
  try {
    read_file((root / "out" / "secret.txt").string(), "load_thing");
    FAIL() << "read outside allowed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("load_thing: denied"), std::string::npos) << e.what();
  }
  fs::create_symlink(root / "out" / "planted.txt", root / "in" / "dangling");
  EXPECT_THROW(write_file_atomic((root / "in" / "dangling").string(), "x"), Error);
  EXPECT_FALSE(fs::exists(root / "out" / "planted.txt"));
  EXPECT_THROW(gate_write((root / "in" / ".." / "out" / "x").string(), "f"), Error);
  EXPECT_EQ(set_path_policy(nullptr), &policy);
  EXPECT_NO_THROW(gate_read((root / "out" / "secret.txt").string(), "f"));
}

TEST_F(PathGateTest, AtomicWritesNeverFollowAPlantedTemporaryName) {
  const fs::path target = root / "in" / "data.bin";
  // The next temporary names this process will use ("data.bin.tmp.PID.N"), each a planted link.
  const std::string used = temp_name(target.string());
  const size_t dot = used.rfind('.');
  const unsigned long next = std::stoul(used.substr(dot + 1)) + 1;
  for (unsigned long n = next; n < next + 3; ++n)
    fs::create_symlink(root / "out" / "secret.txt", used.substr(0, dot + 1) + std::to_string(n));
  write_file_atomic(target.string(), "new");
  EXPECT_EQ(read_file(target.string(), "test"), "new");
  EXPECT_EQ(read_file((root / "out" / "secret.txt").string(), "test"), "secret");
}

}  // namespace
}  // namespace xg
