// tools/common/atomic_file: a file is replaced whole or not at all, and no
// temporary file is left behind, whatever fails (issue #17 item 6).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "spot/error.hpp"
#include "tools/common/atomic_file.hpp"

namespace spot::tools {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("spot_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(path)) ++n;
    return n;
  }
};

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplacesWhole) {
  TempDir d;
  write_file_atomic(d.file("a.txt"), "first");
  EXPECT_EQ(read(d.file("a.txt")), "first");
  write_file_atomic(d.file("a.txt"), "second, longer");
  EXPECT_EQ(read(d.file("a.txt")), "second, longer");
  write_file_atomic(d.file("a.txt"), "");
  EXPECT_EQ(read(d.file("a.txt")), "");
  EXPECT_EQ(d.entries(), 1);
}

TEST(AtomicFile, StreamWithoutCommitKeepsTheEarlierFile) {
  TempDir d;
  write_file_atomic(d.file("r.json"), "earlier");
  try {
    AtomicFile f(d.file("r.json"));
    f.stream() << "half of a new file";
    throw std::runtime_error("a failure midway");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read(d.file("r.json")), "earlier");
  EXPECT_EQ(d.entries(), 1);  // no temporary file left
}

TEST(AtomicFile, CommitPublishes) {
  TempDir d;
  AtomicFile f(d.file("x.csv"));
  f.stream() << "a,b\n1,2\n";
  EXPECT_FALSE(fs::exists(d.file("x.csv")));  // nothing at the path before commit
  f.commit();
  EXPECT_EQ(read(d.file("x.csv")), "a,b\n1,2\n");
  EXPECT_EQ(d.entries(), 1);
}

TEST(AtomicFile, MissingDirectoryNamesThePath) {
  TempDir d;
  const std::string path = d.file("no/such/dir/r.json");
  try {
    write_file_atomic(path, "x");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cannot write"), std::string::npos) << e.what();
  }
  EXPECT_EQ(d.entries(), 0);
}

TEST(AtomicFile, RenameOntoADirectoryFailsAndCleansUp) {
  TempDir d;
  fs::create_directories(d.file("results.json"));
  EXPECT_THROW(write_file_atomic(d.file("results.json"), "x"), InvalidArgument);
  EXPECT_TRUE(fs::is_directory(d.file("results.json")));
  EXPECT_EQ(d.entries(), 1);  // the directory only: the temporary file is removed
}

TEST(AtomicFile, TempPathsAreDistinctAndBesideThePath) {
  const std::string a = temp_path_for("out/r.json"), b = temp_path_for("out/r.json");
  EXPECT_NE(a, b);
  EXPECT_EQ(a.rfind("out/r.json.tmp-", 0), 0u) << a;
}

}  // namespace
}  // namespace spot::tools
