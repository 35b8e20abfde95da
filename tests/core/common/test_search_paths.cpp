// core/common/search_paths.h: $XGRASP_PATH first (in order, empty entries skipped), then the
// user's folder, then the shipped assets; the first existing match wins.
#include "core/common/search_paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

#include "tests/test_util.h"

namespace xg {
namespace {

struct EnvGuard {
  explicit EnvGuard(const char* name) : name_(name) {
    if (const char* v = std::getenv(name)) old_ = v;
  }
  ~EnvGuard() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  const char* name_;
  std::optional<std::string> old_;
};

TEST(SearchPaths, OrderAndOrigins) {
  EnvGuard path("XGRASP_PATH"), config("XDG_CONFIG_HOME");
  ::setenv("XGRASP_PATH", "/a::/b:", 1);
  ::setenv("XDG_CONFIG_HOME", "/cfg", 1);
  auto roots = search_roots("/home/x");
  ASSERT_EQ(roots.size(), 4u);
  EXPECT_EQ(roots[0].path, "/a");
  EXPECT_EQ(roots[1].path, "/b");
  EXPECT_EQ(roots[0].origin, "XGRASP_PATH");
  EXPECT_EQ(roots[2].path, "/cfg/xgrasp");
  EXPECT_EQ(roots[2].origin, "user");
  EXPECT_EQ(roots[3].path, "/home/x/assets");
  EXPECT_EQ(roots[3].origin, "shipped");
}

TEST(SearchPaths, UserFolderFromHome) {
  EnvGuard config("XDG_CONFIG_HOME"), home("HOME");
  ::unsetenv("XDG_CONFIG_HOME");
  ::setenv("HOME", "/users/me", 1);
  EXPECT_EQ(user_config_dir(), "/users/me/.config/xgrasp");
}

TEST(SearchPaths, FirstExistingMatchWins) {
  EnvGuard path("XGRASP_PATH"), config("XDG_CONFIG_HOME");
  const auto dir = test::temp_dir();
  for (const char* root : {"one", "two", "home/assets", "cfg/xgrasp"})
    std::filesystem::create_directories(dir / root / "grippers");
  std::ofstream(dir / "two/grippers/g.lua") << "return {}";
  std::ofstream(dir / "home/assets/grippers/g.lua") << "return {}";
  std::ofstream(dir / "home/assets/grippers/shipped.lua") << "return {}";
  std::ofstream(dir / "cfg/xgrasp/grippers/mine.lua") << "return {}";
  ::setenv("XGRASP_PATH", ((dir / "one").string() + ":" + (dir / "two").string()).c_str(), 1);
  ::setenv("XDG_CONFIG_HOME", (dir / "cfg").c_str(), 1);
  const std::string home = (dir / "home").string();
  EXPECT_EQ(find_in_search_roots(home, "grippers/g.lua"), (dir / "two/grippers/g.lua").string());
  EXPECT_EQ(find_in_search_roots(home, "grippers/mine.lua"),
            (dir / "cfg/xgrasp/grippers/mine.lua").string());
  EXPECT_EQ(find_in_search_roots(home, "grippers/shipped.lua"),
            (dir / "home/assets/grippers/shipped.lua").string());
  EXPECT_EQ(find_in_search_roots(home, "grippers/none.lua"), "");
}

TEST(SearchPaths, HomeOfABuildTreeThenAnInstall) {
  EnvGuard home_env("XGRASP_HOME");
  ::unsetenv("XGRASP_HOME");
  const auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "src/scripts/cli");
  std::filesystem::create_directories(dir / "src/build/bin");
  std::filesystem::create_directories(dir / "prefix/share/xgrasp/scripts/cli");
  std::filesystem::create_directories(dir / "prefix/bin");
  std::filesystem::create_directories(dir / "elsewhere/bin");
  std::string how;
  EXPECT_EQ(find_home((dir / "src/build/bin").string(), &how),
            std::filesystem::weakly_canonical(dir / "src").string());
  EXPECT_EQ(how, "beside the build tree");
  EXPECT_EQ(find_home((dir / "prefix/bin").string(), &how),
            std::filesystem::weakly_canonical(dir / "prefix/share/xgrasp").string());
  EXPECT_EQ(how, "the install's share/xgrasp");
  EXPECT_EQ(find_home((dir / "elsewhere/bin").string(), &how), xg::build::kSourceRoot);
  EXPECT_EQ(how, "the source tree it was built from");
  ::setenv("XGRASP_HOME", "/chosen", 1);
  EXPECT_EQ(find_home((dir / "prefix/bin").string(), &how), "/chosen");
  EXPECT_EQ(how, "$XGRASP_HOME");
}

}  // namespace
}  // namespace xg
