// Tests server/atomic_file.cc: a file appears whole on commit, and not at all otherwise.
#include "server/outputs/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

using boomsim::testing::TempFolder;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, NothingIsVisibleUntilCommitAndNoTempIsLeft) {
  TempFolder dir;
  const fs::path target = dir.path / "out.csv";
  {
    AtomicFile f(target);
    ASSERT_TRUE(f.ok()) << f.error();
    f.write("a,b\n1,2\n");
    EXPECT_FALSE(fs::exists(target));
    ASSERT_TRUE(f.commit());
  }
  EXPECT_EQ(read(target), "a,b\n1,2\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, AnAbandonedWriteLeavesTheOldFileAndNoTemp) {
  TempFolder dir;
  const fs::path target = dir.path / "out.csv";
  ASSERT_TRUE(write_file_atomically(target, "old"));
  {
    AtomicFile f(target);
    f.write("new but never committed");
  }
  EXPECT_EQ(read(target), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, AMissingFolderIsAnErrorNamingThePath) {
  TempFolder dir;
  auto result = write_file_atomically(dir.path / "no" / "such" / "file", "x");
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().find("no/such/file"), std::string::npos) << result.error();
}

}  // namespace
}  // namespace boomsim::server
