// Tests server/daemon/queue.cc: pending jobs start oldest id first, a job queued twice keeps where
// it came from, and a job file is claimed only as a bounded regular file, never through a link.
#include "server/daemon/queue.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

TEST(PendingJobs, StartOldestIdFirstWhateverOrderTheyCameIn) {
  // Ids sort by submission time: the queue is first come, first served.
  const std::string first = "20261214T183535.123456Z-ffffff";
  const std::string second = "20261214T183535.123457Z-000000";
  const std::string third = "20261215T000000.000000Z-3f9a1c";
  PendingJobs queue;
  EXPECT_TRUE(queue.empty());
  EXPECT_FALSE(queue.take());
  queue.add(third, true);
  queue.add(first, false);
  queue.add(second, true);
  EXPECT_TRUE(queue.contains(second));
  EXPECT_FALSE(queue.contains("20261214T183535.123456Z-000000"));
  std::vector<std::string> order;
  while (auto next = queue.take()) order.push_back(next->id);
  EXPECT_EQ(order, (std::vector<std::string>{first, second, third}));
  EXPECT_TRUE(queue.empty());
  EXPECT_FALSE(queue.contains(second));
}

TEST(PendingJobs, AJobQueuedAgainKeepsItsFirstOrigin) {
  // A job found in jobs/ (claimed) and then seen again in new/ must not be claimed twice, and a
  // job still in new/ must be claimed even if a rescan also finds it.
  PendingJobs queue;
  queue.add("20261214T183535.123456Z-3f9a1c", false);
  queue.add("20261214T183535.123456Z-3f9a1c", true);
  queue.add("20261214T183535.123457Z-3f9a1c", true);
  queue.add("20261214T183535.123457Z-3f9a1c", false);
  auto a = queue.take(), b = queue.take();
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(a->from_new);
  EXPECT_TRUE(b->from_new);
  EXPECT_FALSE(queue.take());
}

TEST(Claim, TakesOnlyABoundedRegularFileAndFollowsNoLink) {
  boomsim::testing::TempFolder temp;
  const auto job = temp.path / "job.toml";
  std::ofstream(job) << "[simulation]\nduration = 1\n";
  EXPECT_TRUE(is_bounded_regular_file(job));
  std::filesystem::create_symlink(job, temp.path / "link.toml");
  EXPECT_FALSE(is_bounded_regular_file(temp.path / "link.toml"));
  EXPECT_FALSE(is_bounded_regular_file(temp.path));
  EXPECT_FALSE(is_bounded_regular_file(temp.path / "missing.toml"));
  std::filesystem::resize_file(job, kMaxJobFileBytes);
  EXPECT_TRUE(is_bounded_regular_file(job));
  std::filesystem::resize_file(job, kMaxJobFileBytes + 1);
  EXPECT_FALSE(is_bounded_regular_file(job));
}

}  // namespace
}  // namespace boomsim::server::boomsimd
