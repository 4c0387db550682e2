// Tests server/spool/spool.cc: a status round-trips through JSON; a status.json with a wrong
// type, an unknown state or no object is an error naming the field; ids sort by time.
#include "server/spool/spool.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace boomsim::server
