#include "core/io/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"

namespace fs = std::filesystem;

namespace xg {
namespace {

// The message read_file throws for `path`, or "" when it reads.
std::string read_error(const std::string& path) {
  try {
    read_file(path, "load_thing");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class ReadFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "xg_read_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir = pattern;
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

TEST_F(ReadFileTest, ReadsWhatWasWrittenAtomically) {
  const std::string path = (dir / "a.bin").string();
  std::string data(200000, 'x');
  data[7] = '\0';
  write_file_atomic(path, data);
  EXPECT_EQ(read_file(path, "t"), data);
  write_file_atomic(path, "short");
  EXPECT_EQ(read_file(path, "t"), "short");
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "a.bin");
}

TEST_F(ReadFileTest, RefusesWhatIsNotARegularFile) {
  EXPECT_NE(read_error((dir / "missing").string()).find("No such file"), std::string::npos);
  EXPECT_NE(read_error(dir.string()).find("a folder"), std::string::npos);
  // A link to a device would be read until memory runs out.
  fs::create_symlink("/dev/zero", dir / "zero.png");
  EXPECT_NE(read_error((dir / "zero.png").string()).find("load_thing: cannot read '"),
            std::string::npos);
  EXPECT_NE(read_error((dir / "zero.png").string()).find("not a regular file"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  EXPECT_NE(read_error((dir / "pipe").string()).find("not a regular file"), std::string::npos);
}

TEST_F(ReadFileTest, RefusesFilesOverTheCapBeforeReading) {
  const fs::path big = dir / "big.tiff";
  { std::ofstream(big) << "x"; }
  fs::resize_file(big, kMaxReadBytes + 1);  // sparse: no disk used
  const std::string e = read_error(big.string());
  EXPECT_NE(e.find("more than the 1024 MiB"), std::string::npos) << e;
}

}  // namespace
}  // namespace xg
