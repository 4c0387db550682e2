// Tests server/daemon/intake.cc: an entry of new/ from its lstat: a whole job file is a job; links,
// FIFOs, folders, oversized files and bad names are not; one written in place waits to settle.
#include "server/daemon/intake.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

const std::string kId = "20261214T183535.123456Z-3f9a1c";

struct stat regular_file(off_t size) {
  struct stat st {};
  st.st_mode = S_IFREG | 0644;
  st.st_size = size;
  return st;
}

TEST(Intake, ACompleteJobFileIsQueuedUnderItsId) {
  const struct stat st = regular_file(100);
  const Arrival arrival = examine_arrival(kId + ".toml", &st, /*announced=*/true, 0, 1);
  EXPECT_EQ(arrival.kind, Arrival::job);
  EXPECT_EQ(arrival.id, kId);
  // Found by a rescan and old enough: complete too.
  EXPECT_EQ(examine_arrival(kId + ".toml", &st, false, 1, 1).kind, Arrival::job);
}

TEST(Intake, AFileWrittenInPlaceWaitsToSettle) {
  const struct stat st = regular_file(100);
  EXPECT_EQ(examine_arrival(kId + ".toml", &st, /*announced=*/false, 0.5, 1).kind,
            Arrival::unsettled);
  EXPECT_EQ(examine_arrival(kId + ".toml", &st, false, 0, 0).kind, Arrival::job);
}

TEST(Intake, ABadNameIsNotAJobWhateverItHolds) {
  const struct stat st = regular_file(100);
  for (const std::string& name : {std::string("job.toml"), kId, kId + ".txt", kId + "x.toml",
                                  std::string(".toml"), std::string("..toml")}) {
    const Arrival arrival = examine_arrival(name, &st, true, 10, 1);
    EXPECT_EQ(arrival.kind, Arrival::not_a_job) << name;
    EXPECT_EQ(arrival.why, "its name is not ID.toml") << name;
  }
}

TEST(Intake, LinksFifosAndFoldersAreNotJobs) {
  boomsim::testing::TempFolder temp;
  const auto target = temp.path / "target";
  std::ofstream(target) << "[simulation]\n";
  std::filesystem::create_symlink(target, temp.path / "link");
  ASSERT_EQ(mkfifo((temp.path / "fifo").c_str(), 0600), 0);
  const auto examined = [&](const char* entry) {
    struct stat st {};
    EXPECT_EQ(lstat((temp.path / entry).c_str(), &st), 0) << entry;
    return examine_arrival(kId + ".toml", &st, true, 10, 1);
  };
  EXPECT_EQ(examined("link").kind, Arrival::not_a_job);
  EXPECT_EQ(examined("link").why, "a symbolic link");
  EXPECT_EQ(examined("fifo").why, "not a regular file");
  EXPECT_EQ(examined(".").why, "not a regular file");
  EXPECT_EQ(examined("target").kind, Arrival::job);
}

TEST(Intake, AnOversizedFileIsNotAJob) {
  struct stat st = regular_file(static_cast<off_t>(kMaxJobFileBytes));
  EXPECT_EQ(examine_arrival(kId + ".toml", &st, true, 10, 1).kind, Arrival::job);
  st.st_size += 1;
  const Arrival arrival = examine_arrival(kId + ".toml", &st, true, 10, 1);
  EXPECT_EQ(arrival.kind, Arrival::not_a_job);
  EXPECT_EQ(arrival.why, std::to_string(kMaxJobFileBytes + 1) + " bytes, more than " +
                             std::to_string(kMaxJobFileBytes));
}

TEST(Intake, AnEntryGoneMeanwhileIsLeftAlone) {
  EXPECT_EQ(examine_arrival(kId + ".toml", nullptr, true, 0, 1).kind, Arrival::gone);
  EXPECT_EQ(examine_arrival("bad name", nullptr, true, 0, 1).kind, Arrival::gone);
}

}  // namespace
}  // namespace boomsim::server::boomsimd
