#include "core/io/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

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

// What is in `dir` besides `keep`: temporary files left behind show here.
std::vector<std::string> others(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().filename().string());
  return out;
}

TEST_F(ReadFileTest, ThreadsWritingOnePathLeaveOneWholeFile) {
  const std::string path = (dir / "shared.bin").string();
  std::vector<std::thread> threads;
  std::vector<std::string> errors(8);
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      try {
        for (int k = 0; k < 20; ++k) write_file_atomic(path, std::string(50000 + t, char('a' + t)));
      } catch (const Error& e) {
        errors[size_t(t)] = e.what();
      }
    });
  for (auto& th : threads) th.join();
  for (const auto& e : errors) EXPECT_EQ(e, "");
  const std::string got = read_file(path, "t");
  ASSERT_GE(got.size(), 50000u);
  const int t = int(got.size()) - 50000;
  ASSERT_LT(t, 8);
  EXPECT_EQ(got, std::string(50000 + t, char('a' + t)));  // one writer's whole file
  EXPECT_EQ(others(dir, "shared.bin"), std::vector<std::string>{});
}

// A write the file system refuses halfway (the file size limit stands in for a full disk): the
// error names the path and the reason, the old file stays, and no temporary file is left.
TEST_F(ReadFileTest, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const std::string path = (dir / "kept.json").string();
  write_file_atomic(path, "old");
  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto previous = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomic(path, std::string(100000, 'x'));
  } catch (const Error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find("write_file_atomic: cannot write '" + path + "': File too large"),
            std::string::npos)
      << message;
  EXPECT_EQ(read_file(path, "t"), "old");
  EXPECT_EQ(others(dir, "kept.json"), std::vector<std::string>{});
}

TEST_F(ReadFileTest, TempDirReplacesAFolderWholeOrNotAtAll) {
  const fs::path target = dir / "scene";
  {
    TempDir tmp(target.string(), "save_thing");
    write_file_atomic(tmp.path() + "/a.txt", "one");
    EXPECT_FALSE(fs::exists(target));
    tmp.commit();
  }
  EXPECT_EQ(read_file((target / "a.txt").string(), "t"), "one");
  // Replacing: the old folder's files are gone with it; the new one is all there.
  {
    TempDir tmp(target.string(), "save_thing");
    write_file_atomic(tmp.path() + "/b.txt", "two");
    tmp.commit();
  }
  EXPECT_FALSE(fs::exists(target / "a.txt"));
  EXPECT_EQ(read_file((target / "b.txt").string(), "t"), "two");
  // Not committed (an error between the files): the old folder stays and the temporary one goes.
  try {
    TempDir tmp(target.string(), "save_thing");
    write_file_atomic(tmp.path() + "/c.txt", "three");
    throw Error("stopped halfway");
  } catch (const Error&) {
  }
  EXPECT_EQ(read_file((target / "b.txt").string(), "t"), "two");
  EXPECT_FALSE(fs::exists(target / "c.txt"));
  EXPECT_EQ(others(dir, "scene"), std::vector<std::string>{});
}

}  // namespace
}  // namespace xg
