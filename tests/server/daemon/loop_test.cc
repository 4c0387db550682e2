// Tests server/daemon/loop.cc's checks of the spool it serves, without starting a daemon: which
// folders it refuses to serve, and how it sees that its spool, lock file or jobs/ is gone.
#include "server/daemon/loop.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

namespace fs = std::filesystem;

TEST(FolderRefusal, OnlyAFolderOfTheDaemonsOwnIsServed) {
  boomsim::testing::TempFolder temp;
  EXPECT_FALSE(folder_refusal(temp.path));
  EXPECT_EQ(folder_refusal(temp.path / "missing"), "missing");
  fs::create_directory_symlink(temp.path, temp.path / "link");
  EXPECT_EQ(folder_refusal(temp.path / "link"), "a symbolic link");
  std::ofstream(temp.path / "file") << "x";
  EXPECT_EQ(folder_refusal(temp.path / "file"), "not a folder");
  if (geteuid() != 0) GTEST_SKIP() << "giving a folder to another user needs root";
  fs::create_directory(temp.path / "theirs");
  ASSERT_EQ(chown((temp.path / "theirs").c_str(), 4242, 4242), 0);
  EXPECT_EQ(folder_refusal(temp.path / "theirs"),
            "owned by uid 4242, not this daemon's (uid " + std::to_string(geteuid()) + ")");
}

class SpoolGone : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(spool.create());
    lock_fd = open(spool.lock_file().c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    ASSERT_GE(lock_fd, 0);
    ASSERT_EQ(lstat(spool.root().c_str(), &served.root), 0);
    ASSERT_EQ(lstat(spool.jobs().c_str(), &served.jobs), 0);
  }
  void TearDown() override { close(lock_fd); }

  boomsim::testing::TempFolder temp;
  Spool spool{temp.path / "spool"};
  int lock_fd = -1;
  ServedFolders served;
};

TEST_F(SpoolGone, NotWhileTheSpoolAndItsLockAreThere) {
  EXPECT_FALSE(spool_gone(spool, lock_fd, served));
}

TEST_F(SpoolGone, WhenTheLockFileIsRemovedOrReplaced) {
  const std::string why =
      "the lock file " + spool.lock_file().string() + " was removed or replaced";
  fs::remove(spool.lock_file());
  EXPECT_EQ(spool_gone(spool, lock_fd, served), why);
  std::ofstream(spool.lock_file()) << "1\n";  // a new file of the same name is not the lock
  EXPECT_EQ(spool_gone(spool, lock_fd, served), why);
}

TEST_F(SpoolGone, WhenTheSpoolIsReplaced) {
  // The lock moves with the old folder; a new folder of the same name holds a new lock file.
  fs::rename(spool.root(), temp.path / "old");
  EXPECT_TRUE(spool_gone(spool, lock_fd, served));
  ASSERT_TRUE(spool.create());
  fs::rename(temp.path / "old" / "boomsimd.lock", spool.lock_file());
  EXPECT_EQ(spool_gone(spool, lock_fd, served),
            "the spool " + spool.root().string() + " was removed or replaced");
}

// jobs/ moved away while a job ran: the daemon went on writing into the moved folder and lost
// the result. Like a removed spool, it is a reason to stop.
TEST_F(SpoolGone, WhenItsJobsFolderIsMovedAwayOrReplaced) {
  const std::string why = "the spool's " + spool.jobs().string() + " was moved away or replaced";
  fs::rename(spool.jobs(), temp.path / "jobs.moved");
  EXPECT_EQ(spool_gone(spool, lock_fd, served), why);
  fs::create_directory(spool.jobs());  // a new folder of the same name is not the one served
  EXPECT_EQ(spool_gone(spool, lock_fd, served), why);
}

}  // namespace
}  // namespace boomsim::server::boomsimd
