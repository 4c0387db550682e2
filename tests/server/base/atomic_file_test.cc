// Tests server/outputs/atomic_file.cc: a file appears whole on commit, and not at all otherwise.
#include "server/base/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>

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

TEST(AtomicFile, FolderSyncAndPublishFailuresAreErrorsNamingThePath) {
  TempFolder dir;
  EXPECT_TRUE(fsync_folder(dir.path));
  auto missing = fsync_folder(dir.path / "gone");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("gone"), std::string::npos) << missing.error();
  auto published = publish_file(dir.path / "never-written.mp4", dir.path / "video.mp4");
  ASSERT_FALSE(published);
  EXPECT_NE(published.error().find("never-written.mp4"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir.path / "video.mp4"));
}

// Output files are shared like any tool's (0666 & ~umask); spool state stays the owner's.
TEST(AtomicFile, ModesFollowTheUmaskOrStayPrivate) {
  TempFolder dir;
  ASSERT_TRUE(write_file_atomically(dir.path / "shared", "x"));
  ASSERT_TRUE(
      write_file_atomically(dir.path / "private", "x", Durability::none, FileMode::owner_only));
  const auto mode = [](const fs::path& p) {
    return static_cast<unsigned>(fs::status(p).permissions() & fs::perms::all);
  };
  EXPECT_EQ(mode(dir.path / "shared"), shared_file_mode());
  EXPECT_EQ(mode(dir.path / "private"), 0600u);
  const mode_t mask = umask(0);
  umask(mask);
  EXPECT_EQ(shared_file_mode(), 0666u & ~static_cast<unsigned>(mask));
}

TEST(ReadWholeFile, RefusesLinksWhereAskedFifosAndOversizedFiles) {
  TempFolder dir;
  ASSERT_TRUE(write_file_atomically(dir.path / "file", "hello"));
  EXPECT_EQ(read_whole_file(dir.path / "file", false).value(), "hello");
  fs::create_symlink(dir.path / "file", dir.path / "link");
  EXPECT_EQ(read_whole_file(dir.path / "link", true).value(), "hello");
  EXPECT_FALSE(read_whole_file(dir.path / "link", false));
  ASSERT_EQ(mkfifo((dir.path / "fifo").c_str(), 0600), 0);
  auto fifo = read_whole_file(dir.path / "fifo", true);  // must not block waiting for a writer
  ASSERT_FALSE(fifo);
  EXPECT_NE(fifo.error().find("not a regular file"), std::string::npos);
  EXPECT_FALSE(read_whole_file(dir.path / "file", true, 4));
  EXPECT_FALSE(read_whole_file(dir.path / "missing", true));
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// The output folder of figures, report and fetch: made with its parents; a link at it refused
// (its target untouched) or with replace_link removed and a folder made; a file there refused.
TEST(MakeOutputFolder, MakesAFolderAndNeverFollowsALinkAtIt) {
  testing::TempFolder dir;
  ASSERT_TRUE(make_output_folder(dir.path / "a" / "b", false));
  EXPECT_TRUE(std::filesystem::is_directory(dir.path / "a" / "b"));
  ASSERT_TRUE(make_output_folder(dir.path / "a" / "b", false));  // there already: fine
  std::filesystem::create_directory(dir.path / "target");
  std::filesystem::create_directory_symlink(dir.path / "target", dir.path / "link");
  auto refused = make_output_folder(dir.path / "link", false);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("is a symbolic link"), std::string::npos) << refused.error();
  EXPECT_TRUE(std::filesystem::is_symlink(dir.path / "link"));
  ASSERT_TRUE(make_output_folder(dir.path / "link", true));
  EXPECT_FALSE(std::filesystem::is_symlink(dir.path / "link"));
  EXPECT_TRUE(std::filesystem::is_directory(dir.path / "link"));
  EXPECT_TRUE(std::filesystem::is_directory(dir.path / "target"));
  std::ofstream(dir.path / "file") << "x";
  EXPECT_FALSE(make_output_folder(dir.path / "file", true));
}

}  // namespace
}  // namespace boomsim::server
