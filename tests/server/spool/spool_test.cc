// Tests server/spool/spool.cc: a status round-trips through JSON; a status.json with a wrong
// type, an unknown state or no object is an error naming the field; ids sort by time.
#include "server/spool/spool.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

TEST(JobStatus, RoundTripsThroughJson) {
  JobStatus s;
  s.id = new_job_id();
  s.name = "paper";
  s.state = JobState::failed;
  s.stage = "video";
  s.progress = 0.5;
  s.attempts = 2;
  s.requeues = 1;
  s.exit_code = 3;
  s.message = "simulation failed";
  s.submitted = submitted_time(s.id);
  s.started = now_iso();
  s.worker_pid = 1234;
  s.worker_start = 98765;
  auto back = JobStatus::from_json(s.to_json());
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->to_json(), s.to_json());
}

TEST(JobStatus, AWrongFieldIsAnErrorNamingIt) {
  const std::vector<std::pair<nlohmann::json, std::string>> cases = {
      {nlohmann::json::array(), "expected an object"},
      {{{"state", "RUNNING"}, {"progress", "half"}}, "progress: expected a number"},
      {{{"state", "RUNNING"}, {"worker_pid", 1.5}}, "worker_pid: expected an integer"},
      {{{"state", "RUNNING"}, {"worker_start", -4}}, "worker_start: expected an integer"},
      {{{"state", "RUNNING"}, {"exit_code", "0"}}, "exit_code: expected an integer"},
      {{{"state", "UNREADABLE"}}, "state: expected one of PENDING"},
      {{{"state", "FOREIGN"}}, "state: expected one of PENDING"},  // shown, never stored
      {{{"state", "RUNNING"}, {"message", 3}}, "message: expected a string"},
  };
  for (const auto& [json, why] : cases) {
    auto s = JobStatus::from_json(json);
    ASSERT_FALSE(s) << json.dump();
    EXPECT_NE(s.error().find(why), std::string::npos) << s.error();
  }
}

TEST(JobIds, AreValidAndSortByTime) {
  const std::string a = new_job_id(), b = new_job_id();
  EXPECT_TRUE(valid_job_id(a));
  EXPECT_LE(a.substr(0, 23), b.substr(0, 23));  // the time part, to the microsecond
  EXPECT_FALSE(valid_job_id("../etc"));
  EXPECT_EQ(to_string(JobState::completing), std::string("COMPLETING"));
  EXPECT_EQ(enum_from_name<JobState>("TIMEOUT"), JobState::timeout);
}

// A folder in jobs/ that is not of jobs/'s owner (the daemon's), or a link there, was PENDING
// for ever: it is FOREIGN, saying whose it is.
TEST(Spool, AJobsFolderOfAnotherUidOrALinkIsForeign) {
  if (geteuid() != 0) GTEST_SKIP() << "another user's folder needs root to make";
  testing::TempFolder dir;
  const Spool spool(dir.path / "spool");
  ASSERT_TRUE(spool.create());
  const std::string other = new_job_id(), linked = new_job_id(), own = new_job_id();
  for (const std::string& id : {other, own}) {
    std::filesystem::create_directory(spool.job_folder(id));
    std::ofstream(spool.job_folder(id) / "job.toml") << "name = \"x\"\n";
  }
  ASSERT_EQ(chown(spool.job_folder(other).c_str(), 12345, 12345), 0);
  std::filesystem::create_directory_symlink(dir.path, spool.job_folder(linked));
  const auto a = spool.status(other), b = spool.status(linked), c = spool.status(own);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->state, JobState::foreign);
  EXPECT_EQ(a->owner, 12345);
  EXPECT_NE(a->message.find("is a folder of uid 12345"), std::string::npos) << a->message;
  EXPECT_EQ(b->state, JobState::foreign);
  EXPECT_NE(b->message.find("is a symbolic link"), std::string::npos) << b->message;
  EXPECT_EQ(c->state, JobState::pending);  // claimed, not yet started
  EXPECT_EQ(spool.list()->size(), 3u);
}

}  // namespace
}  // namespace boomsim::server
