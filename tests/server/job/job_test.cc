// Tests server/job/job.cc and server/job/job_writer.cc: each kind of validation error names the
// line and key; the resolved job reads back to the same job; assets/jobs/paper.toml is the default.
#include "server/job/job.h"
#include "server/base/number_format.h"
#include "sim/model.h"
#include "sim/path.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

// The one problem a job text gives; fails the test if it parses or gives several.
std::string only_problem(const std::string& text) {
  auto job = parse_job(text, "job.toml");
  if (job) {
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
  }
  EXPECT_EQ(job.error().problems.size(), 1u) << job.error().message();
  return job.error().problems.front();
}

void expect_problem(const std::string& text, const std::string& where, const std::string& key,
                    const std::string& accepted) {
  const std::string p = only_problem(text);
  EXPECT_EQ(p.rfind("job.toml:" + where + ": ", 0), 0u) << p;
  EXPECT_NE(p.find(key), std::string::npos) << p;
  EXPECT_NE(p.find(accepted), std::string::npos) << p;
}

TEST(JobValidation, SyntaxErrorNamesTheLine) {
  expect_problem("name = \"x\"\n[vehicle]\nl1 = = 3\n", "3:6", "(syntax)", "");
}

TEST(JobValidation, UnknownKeyIsATypoWithASuggestion) {
  expect_problem("[vehicle]\nl1 = 7.5\nmass1 = 600\n", "3:1", "vehicle.mass1",
                 "unknown key; accepted: one of the keys model, modes, l1");
  expect_problem("[vehicel]\n", "1:2", "vehicel", "did you mean 'vehicle'?");
  expect_problem("[simulation]\nrtoll = 1e-6\n", "2:1", "simulation.rtoll", "did you mean 'rtol'?");
}

TEST(JobValidation, WrongTypeSaysWhatIsAccepted) {
  expect_problem("[vehicle]\nl1 = \"long\"\n", "2:6", "vehicle.l1", "got a string");
  expect_problem("vehicle = 3\n", "1:11", "vehicle",
                 "got an integer; accepted: a table ([vehicle])");
  expect_problem("[simulation]\nmax_steps = 1.5\n", "2:13", "simulation.max_steps", "an integer");
}

// Values that passed validation and always failed at run time are refused; the sample limit is
// the count a run makes, so exactly kMaxSamples is accepted (it was refused, off by one).
TEST(JobValidation, WhatARunCannotMeetIsRefusedAndTheSampleLimitIsExact) {
  expect_problem("[simulation]\nduration = 5e-324\n", "2:12", "simulation.duration", ">= 1e-06");
  expect_problem("[simulation]\natol = 1e-320\n", "2:8", "simulation.atol", ">= 1e-20");
  expect_problem("[simulation]\nmax_steps = 20000001\n", "2:13", "simulation.max_steps",
                 "an integer from 1 to 20000000 (each step is a row of steps.csv");
  auto exact = parse_job("[simulation]\nduration = 2\nsample_interval = 0.000001000001\n", "j");
  ASSERT_TRUE(exact) << exact.error().message();
  EXPECT_EQ(sim::sample_count(exact->scenario.solver), kMaxSamples);
  expect_problem("[simulation]\nduration = 2\nsample_interval = 1e-6\n", "3:19",
                 "simulation.sample_interval", "asks for 2000001 samples; at most 2000000");
  expect_problem("outputs = [\"csv\"]\n[simulation]\nduration = 1e6\nsample_interval = 1e-300\n",
                 "4:19", "simulation.sample_interval", "at most 2000000");
}

TEST(JobValidation, AServersLimitsNameTheKeyOverThem) {
  JobLimits limits;
  limits.max_steps = 1000;
  auto job = parse_job("[simulation]\nmax_steps = 1001\n", "j");
  ASSERT_TRUE(job);
  EXPECT_EQ(over_limits(*job, limits),
            "simulation.max_steps 1001 is over this server's limit of 1000 (each step is a row "
            "of steps.csv)");
  limits.max_steps = 1001;
  EXPECT_EQ(over_limits(*job, limits), std::nullopt);
  limits.max_duration = 19.5;
  EXPECT_EQ(over_limits(*job, limits),
            "simulation.duration 20 s is over this server's limit of 19.5 s");
}

TEST(JobValidation, NanAndInfAreRejected) {
  expect_problem("[vehicle]\nm1 = nan\n", "2:6", "vehicle.m1", "got nan");
  expect_problem("[initial]\ntheta2 = -inf\n", "2:10", "initial.theta2", "got -inf");
}

TEST(JobValidation, OutOfRangeNumbersAreRejected) {
  expect_problem("[vehicle]\nl2 = -8.5\n", "2:6", "vehicle.l2", "> 0");
  expect_problem("[controller]\nc1 = 0\n", "2:6", "controller.c1", "> 0");
  expect_problem("[simulation]\nrtol = 0.5\n", "2:8", "simulation.rtol", "<= 0.1");
  expect_problem("[simulation]\ndivergence_deflection = -0.1\n", "2:25",
                 "simulation.divergence_deflection", ">= 0");
  expect_problem("[vehicle]\ndamping = [0.1, -0.2]\n", "2:17", "vehicle.damping[1]", ">= 0");
}

TEST(JobValidation, UnknownChoicesListTheAcceptedOnes) {
  expect_problem("[vehicle]\nmodel = \"rigid\"\n", "2:9", "vehicle.model",
                 "\"paper\", \"consistent\", \"full\"");
  expect_problem("[controller]\nactuation = \"all\"\n", "2:13", "controller.actuation",
                 "\"full\", \"joints\"");
  expect_problem("[reference]\nkind = \"sine\"\n", "2:8", "reference.kind", "\"paper-ramp\"");
}

TEST(JobValidation, IntegratorChoicesAreCheckedAgainstTheMethod) {
  expect_problem("[simulation]\nmethod = \"rk4\"\n", "2:10", "simulation.method",
                 "\"auto\", \"bdf\", \"adams\", \"erk\"");
  expect_problem("[simulation]\nmethod = \"erk\"\nerk_table = \"rk4\"\n", "3:13",
                 "simulation.erk_table", "\"dormand-prince-7-4-5\", \"verner-8-5-6\"");
  expect_problem("[simulation]\nmethod = \"bdf\"\nmax_order = 6\n", "3:13", "simulation.max_order",
                 "5");
  expect_problem("[simulation]\nmax_order = 6\n", "2:13", "simulation.max_order", "5");
  expect_problem("[simulation]\nmethod = \"erk\"\nmax_order = 3\n", "3:13", "simulation.max_order",
                 "with method = \"bdf\", \"adams\" or \"auto\"");
  auto adams = parse_job("[simulation]\nmethod = \"adams\"\nmax_order = 12\n", "job.toml");
  ASSERT_TRUE(adams) << adams.error().message();
  EXPECT_EQ(adams->scenario.solver.max_order, 12);
  auto erk =
      parse_job("[simulation]\nmethod = \"erk\"\nerk_table = \"verner-8-5-6\"\n", "job.toml");
  ASSERT_TRUE(erk) << erk.error().message();
  EXPECT_EQ(erk->scenario.solver.erk_table, sim::ErkTable::verner_8_5_6);
  EXPECT_EQ(erk->scenario.solver.max_order, 0);
}

TEST(JobValidation, KeysOfAnotherReferenceKindAreRejected) {
  expect_problem("[reference]\nkind = \"paper-ramp\"\ntheta2_rate = 0.1\n", "3:1",
                 "reference.theta2_rate", "accepted: one of the keys kind");
}

TEST(JobValidation, AbsurdSampleCountsAreRejectedBeforeRunning) {
  expect_problem("outputs = [\"csv\"]\n[simulation]\nduration = 100000\nsample_interval = 0.0001\n",
                 "4:19", "simulation.sample_interval", "at most 2000000");
  expect_problem("[simulation]\nduration = 1\nsample_interval = 2\n", "3:19",
                 "simulation.sample_interval", "got 2; accepted: at most simulation.duration (1)");
}

TEST(JobValidation, NameMustBeASafeFolderName) {
  expect_problem("name = \"../etc\"\n", "1:8", "name", "letters, digits");
  expect_problem("name = \"\"\n", "1:8", "name", "1 to 64");
}

TEST(JobValidation, QuinticNeedsTimeToMove) {
  expect_problem("[reference]\nkind = \"quintic\"\nstart_time = 5\nend_time = 5\n", "4:12",
                 "reference.end_time", "later than");
}

TEST(JobValidation, EveryProblemIsReportedAtOnce) {
  auto job = parse_job("[vehicle]\nl1 = -1\nl2 = nan\n[simulation]\nmethod = \"rk4\"\n", "j.toml");
  ASSERT_FALSE(job);
  EXPECT_EQ(job.error().problems.size(), 3u) << job.error().message();
}

TEST(JobValidation, BadFigureOptionsAreRejected) {
  expect_problem("[figures]\nsets = [\"paper\", \"colour\"]\n", "2:18", "figures.sets[1]",
                 "\"paper\", \"modes\", \"forces\", \"energy\", \"solver\"");
  expect_problem("[figures]\nformats = [\"jpg\"]\n", "2:12", "figures.formats[0]",
                 "\"png\", \"svg\"");
  expect_problem("[figures]\nformats = []\n", "2:11", "figures.formats", "non-empty");
  expect_problem("[figures]\nwidth = 0\n", "2:9", "figures.width", "from 200 to 8000");
  expect_problem("[figures]\nheight = 1e4\n", "2:10", "figures.height", "an integer");
  expect_problem("[figures]\ndpi = 20\n", "2:7", "figures.dpi", "from 50 to 1200");
  expect_problem("[figures]\nsets = [\"paper\", \"paper\"]\n", "2:18", "figures.sets[1]", "twice");
}

TEST(JobParsing, FigureOptionsAreRead) {
  auto job = parse_job(
      "[figures]\nsets = [\"modes\", \"paper\"]\nformats = [\"svg\"]\nwidth = 800\n", "j.toml");
  ASSERT_TRUE(job) << job.error().message();
  EXPECT_EQ(job->figures.sets, (std::vector<std::string>{"modes", "paper"}));
  EXPECT_EQ(job->figures.formats, std::vector<render::FigureFormat>{render::FigureFormat::svg});
  EXPECT_EQ(job->figures.canvas.width, 800);
  EXPECT_EQ(job->figures.canvas.height, 1000);
}

// [csv] columns: distinct derived names, in the job's order, read back from the resolved job; the
// path's columns only with a path to measure from.
TEST(JobParsing, CsvColumnsAreReadInOrderAndTheTrackColumnsNeedAPath) {
  auto job = parse_job("[csv]\ncolumns = [\"platform_speed\", \"joint2\"]\n", "j.toml");
  ASSERT_TRUE(job) << job.error().message();
  EXPECT_EQ(job->csv_columns,
            (std::vector<DerivedColumn>{DerivedColumn::platform_speed, DerivedColumn::joint2}));
  auto again = parse_job(resolved_job_toml(*job), "again.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(again->csv_columns, job->csv_columns);
  expect_problem("[csv]\ncolumns = [\"speed\"]\n", "2:12", "csv.columns[0]", "\"platform_speed\"");
  expect_problem("[csv]\ncolumns = [\"joint2\", \"joint2\"]\n", "2:22", "csv.columns[1]", "twice");
  expect_problem("[csv]\ncolumns = [\"cross_track\"]\n", "2:12", "csv.columns[0]",
                 "reference.kind = \"platform-path\"");
}

TEST(JobParsing, ControllerModelDefaultsToThePlantAndOverridesKeys) {
  auto job = parse_job("[vehicle]\nload = 200\n[controller.model]\nload = 150\n", "j.toml");
  ASSERT_TRUE(job) << job.error().message();
  EXPECT_EQ(job->scenario.vehicle.load, 200);
  EXPECT_EQ(job->scenario.controller.model.load, 150);
  EXPECT_EQ(job->scenario.controller.model.l1, job->scenario.vehicle.l1);

  auto same = parse_job("[vehicle]\nmodel = \"full\"\nm1 = 700\n", "j.toml");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->scenario.controller.model, same->scenario.vehicle);
}

TEST(JobParsing, ScalarDampingAppliesToBothBooms) {
  auto job = parse_job("[vehicle]\ndamping = 0.02\n", "j.toml");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->scenario.vehicle.damping[0], 0.02);
  EXPECT_EQ(job->scenario.vehicle.damping[1], 0.02);
}

TEST(JobParsing, TheEmbeddedDefaultIsSectionFour) {
  auto job = parse_job(default_job_text(), "default");
  ASSERT_TRUE(job);
  const sim::Scenario& s = job->scenario;
  EXPECT_EQ(s.vehicle.l1, 7.5);
  EXPECT_EQ(s.vehicle.EI2, 5e8);
  EXPECT_EQ(s.initial.x1[1], 0.52);
  EXPECT_EQ(s.controller.c1, 20);
  EXPECT_EQ(s.reference.kind(), sim::ReferenceKind::paper_ramp);
  EXPECT_EQ(s.solver.duration, 20);
}

TEST(JobParsing, PaperTomlIsTheEmbeddedDefault) {
  std::ifstream in(BOOMSIM_SOURCE_DIR "/assets/jobs/paper.toml");
  ASSERT_TRUE(in);
  std::ostringstream text;
  text << in.rdbuf();
  auto from_file = parse_job(text.str(), "paper.toml");
  ASSERT_TRUE(from_file) << from_file.error().message();
  EXPECT_EQ(*from_file, *parse_job(default_job_text(), "default"));
}

TEST(JobValidation, BadVideoOptionsAreRejected) {
  expect_problem("[video]\nwidth = 641\n", "2:9", "video.width", "even");
  expect_problem("[video]\nheight = 4000\n", "2:10", "video.height", "from 64 to 2160");
  expect_problem("[video]\nfps = 0\n", "2:7", "video.fps", "from 1 to 120");
  expect_problem("[video]\ncamera = \"top\"\n", "2:10", "video.camera", "\"three-quarter\"");
  expect_problem("[video]\nexaggeration = \"big\"\n", "2:16", "video.exaggeration",
                 "\"auto\" or a finite number");
  expect_problem("[video]\nexaggeration = -3\n", "2:16", "video.exaggeration", "> 0");
  expect_problem("[video]\nspeed = 0\n", "2:9", "video.speed", ">= 0.001");
  expect_problem("[video]\nspeed = \"fast\"\n", "2:9", "video.speed",
                 "\"auto\" or a finite number");
  auto auto_speed = parse_job("[video]\nspeed = \"auto\"\n", "job.toml");
  ASSERT_TRUE(auto_speed) << auto_speed.error().message();
  EXPECT_TRUE(auto_speed->video.auto_speed);
  // Written back as "auto", and read again the same.
  auto again = parse_job(resolved_job_toml(*auto_speed), "again.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_TRUE(again->video.auto_speed);
  expect_problem("[video]\ninsets = 1\n", "2:10", "video.insets", "true or false");
  expect_problem("[video]\nstills = [0.1, 30]\n", "2:16", "video.stills[1]",
                 "from 0 to simulation.duration (20 s)");
  expect_problem("[video]\nstills = [0.1, 0.1001]\n", "2:16", "video.stills[1]",
                 "same file still_0.100.png");
  expect_problem("[video]\nantialias = \"ssaa\"\n", "2:13", "video.antialias", "\"fxaa\"");
  expect_problem("[simulation]\nduration = 2000\nsample_interval = 0.1\n[video]\nfps = 60\n", "5:7",
                 "video.fps", "at most 36000");
  expect_problem("[simulation]\nduration = 2000\nsample_interval = 0.1\n[video]\nspeed = 0.5\n",
                 "5:9", "video.speed", "120000 frames");
  // The default video is held to the same limit: the problem points at the duration.
  expect_problem("[simulation]\nduration = 2000\nsample_interval = 0.1\n", "2:12",
                 "simulation.duration", "60000 frames");
}

TEST(JobValidation, AVideoLeftOutOfTheOutputsMayBeAnyLength) {
  auto long_run = parse_job(
      "outputs = [\"csv\"]\n[simulation]\nduration = 2000\nsample_interval = 0.1\n", "long");
  ASSERT_TRUE(long_run) << long_run.error().message();
  // `boomsim run --only video` asks for it anyway: video_too_long says why that cannot run.
  ASSERT_TRUE(video_too_long(*long_run));
  EXPECT_NE(video_too_long(*long_run)->find("60000 frames"), std::string::npos);
  EXPECT_FALSE(video_too_long(*parse_job("", "default")));
}

TEST(JobValidation, OutputsAreDistinctKnownNames) {
  expect_problem("outputs = [\"csv\", \"movie\"]\n", "1:11", "outputs", "\"video\"");
  expect_problem("outputs = [\"csv\", \"csv\"]\n", "1:11", "outputs", "distinct");
  expect_problem("outputs = \"csv\"\n", "1:11", "outputs", "an array");
}

TEST(JobDefaults, VideoIs720p30WithStillsInTheTransientAndAtTheEnd) {
  auto paper = parse_job(default_job_text(), "default");
  ASSERT_TRUE(paper);
  EXPECT_EQ(paper->video.width, 1280);
  EXPECT_EQ(paper->video.height, 720);
  EXPECT_EQ(paper->video.fps, 30);
  EXPECT_EQ(paper->video.stills, (std::vector<double>{0.0, 0.1, 0.5, 20.0}));
  auto short_run = parse_job("[simulation]\nduration = 0.3\n", "short");
  ASSERT_TRUE(short_run);
  EXPECT_EQ(short_run->video.stills, (std::vector<double>{0.0, 0.1, 0.3}));
  auto at_a_still = parse_job("[simulation]\nduration = 0.1004\n", "at a still");
  ASSERT_TRUE(at_a_still);
  EXPECT_EQ(at_a_still->video.stills, (std::vector<double>{0.0, 0.1})) << "one still_0.100.png";
}

TEST(ResolvedJob, ReadsBackToTheSameJob) {
  const char* jobs[] = {
      "",
      "name = \"mismatch\"\n[vehicle]\nmodel = \"full\"\nload = 200\ndamping = [0.01, 0.03]\n"
      "[controller]\nactuation = \"joints\"\nc1 = 12.5\n[controller.model]\nload = 150\n"
      "[initial]\nq11 = 0.001\nq21_dot = -0.3\n[simulation]\nmethod = \"adams\"\n"
      "max_step = 0.001\nrtol = 3.3e-9\ndivergence_deflection = 0.025\n",
      "[reference]\nkind = \"ramp\"\ntheta1_rate = 0.01\n",
      "[reference]\nkind = \"quintic\"\ntheta2_end = 1.1\nend_time = 7.25\n",
      "[figures]\nsets = [\"solver\", \"energy\"]\nformats = [\"svg\", \"png\"]\ndpi = 300\n",
      "[video]\nwidth = 1920\nheight = 1080\nfps = 60\nspeed = 0.1\nexaggeration = 250\n"
      "camera = \"follow\"\nfov = 55\ndistance = 22.5\ninsets = false\nantialias = \"msaa2\"\n"
      "stills = [0.05, 1.5]\nqueue_frames = 3\n",
      "[simulation]\nduration = 3\n",  // default stills follow the duration
      "outputs = [\"video\", \"csv\"]\n",
      "outputs = []\n",
      // Found by the fuzzer: long runs whose default video was over the frame limit were
      // accepted and their resolved jobs refused; a run ending within a millisecond of the
      // default still at 0.1 s gave two stills of one file name.
      "[simulation]\nduration = 1000\nsample_interval = 0.1\n",
      "outputs = [\"csv\"]\n[simulation]\nduration = 2010\n",
      "[simulation]\nduration = 0.10001531464820\n",
  };
  for (const char* text : jobs) {
    auto job = parse_job(text, "j.toml");
    ASSERT_TRUE(job) << job.error().message();
    const std::string resolved = resolved_job_toml(*job);
    auto again = parse_job(resolved, "job.resolved.toml");
    ASSERT_TRUE(again) << again.error().message() << resolved;
    EXPECT_EQ(*again, *job) << resolved;
  }
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(JobValidation, TheRealVehicleSectionsAreReadAndRoundTrip) {
  const std::string text =
      "[controller]\nsample_period = 0.002\ndelay = 0.001\n"
      "[actuators]\ntorque_limit = [4e5, 2e5]\nrate_limit = 1e6\nbandwidth = [150, 120]\n"
      "[sensors]\nsigma = { theta = 1e-5, q_dot = 1e-3 }\nseed = 42\ncounts_per_rev = 65536\n"
      "joint_angle = \"root-tangent\"\n"
      "[disturbance]\nwind_speed = -12.5\nwind_start = 2\ngust_amplitude = 3\ngust_period = 4\n"
      "boom_area_per_length = 0.4\npayload_steps = [{ time = 8, load = 230 }, { time = 12, "
      "load = 150 }]\n";
  auto job = parse_job(text, "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  const sim::Scenario& s = job->scenario;
  ASSERT_TRUE(s.sampled());
  EXPECT_EQ(s.sampled()->period, 0.002);
  EXPECT_EQ(s.sampled()->delay, 0.001);
  EXPECT_EQ(s.actuators.torque_limit[1], 2e5);
  EXPECT_EQ(s.actuators.rate_limit[0], 1e6);
  EXPECT_EQ(s.actuators.rate_limit[1], 1e6);
  EXPECT_EQ(s.sensors.sigma_theta, 1e-5);
  EXPECT_EQ(s.sensors.sigma_q_dot, 1e-3);
  EXPECT_EQ(s.sensors.seed, 42u);
  EXPECT_EQ(s.sensors.joint_angle, sim::JointAngle::root_tangent);
  EXPECT_EQ(s.disturbance.wind_speed, -12.5);
  ASSERT_EQ(s.disturbance.payload_steps.size(), 2u);
  EXPECT_EQ(s.disturbance.payload_steps[1].load, 150);
  auto again = parse_job(resolved_job_toml(*job), "job.resolved.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(*again, *job);
}

TEST(JobValidation, EveryRealVehicleKeyIsCheckedWithLineAndKey) {
  expect_problem("[actuators]\ntorque_limit = [1e5, -1]\n", "2:22", "actuators.torque_limit[1]",
                 ">= 0");
  expect_problem("[actuators]\nbandwidth = \"fast\"\n", "2:13", "actuators.bandwidth",
                 "an array of two");
  expect_problem("[actuators]\nslew = 3\n", "2:1", "actuators.slew", "rate_limit");
  expect_problem("[sensors]\nsigma = { angle = 1e-3 }\n", "2:11", "sensors.sigma.angle",
                 "theta, theta_dot, q, q_dot");
  expect_problem("[sensors]\njoint_angle = \"tip\"\n", "2:15", "sensors.joint_angle",
                 "\"root-tangent\"");
  expect_problem("[sensors]\nseed = -1\n", "2:8", "sensors.seed", "an integer from 0");
  expect_problem("[disturbance]\nwind_speed = 1e3\n", "2:14", "disturbance.wind_speed", "<= 100");
  expect_problem("[disturbance]\npayload_steps = [{ time = 3 }]\n", "2:18",
                 "disturbance.payload_steps[0]", "needs both time and load");
  expect_problem("[disturbance]\npayload_steps = [{ time = 3, load = 10, who = 1 }]\n", "2:41",
                 "disturbance.payload_steps[0].who", "time, load");
  expect_problem("[disturbance]\npayload_steps = [3]\n", "2:18", "disturbance.payload_steps[0]",
                 "tables { time = s, load = kg }");
}

TEST(JobValidation, ImpossibleCombinationsNameBothKeys) {
  // Noise or quantisation with a continuous controller.
  expect_problem("[sensors]\nsigma = { theta = 1e-4 }\n", "2:9", "sensors.sigma",
                 "controller.sample_period > 0");
  expect_problem("[sensors]\ncounts_per_rev = 4096\n", "2:18", "sensors.counts_per_rev",
                 "controller.sample_period > 0");
  // A delay without sampling, or as long as the run.
  expect_problem("[controller]\ndelay = 0.01\n", "2:9", "controller.delay",
                 "controller.sample_period > 0");
  expect_problem("[controller]\nsample_period = 0.01\ndelay = 30\n", "3:9", "controller.delay",
                 "shorter than simulation.duration (20)");
  expect_problem("[controller]\nsample_period = 25\n", "2:17", "controller.sample_period",
                 "less than simulation.duration (20)");
  expect_problem("[controller]\nsample_period = 1e-6\n", "2:17", "controller.sample_period",
                 "more than simulation.max_steps");
  // What a hostile job could make boomsim hold: commands in flight, rows of measured.csv.
  expect_problem("[controller]\nsample_period = 1e-5\ndelay = 10\n", "3:9", "controller.delay",
                 "commands in flight");
  expect_problem(
      "[controller]\nsample_period = 5e-6\n[sensors]\njoint_angle = \"root-tangent\"\n"
      "[simulation]\nmax_steps = 20000000\n",
      "2:17", "controller.sample_period", "measured.csv would hold");
  // A rate limit without a lag; a lag without a sampled controller.
  expect_problem("[controller]\nsample_period = 0.01\n[actuators]\nrate_limit = [1e6, 0]\n", "4:14",
                 "actuators.rate_limit[0]", "actuators.bandwidth[0] > 0");
  expect_problem("[actuators]\nbandwidth = 100\n", "2:13", "actuators.bandwidth",
                 "controller.sample_period > 0");
  // A gust without a period, wind after the end, payload steps out of order or outside the run.
  expect_problem("[disturbance]\ngust_amplitude = 2\n", "1:1", "disturbance.gust_period",
                 "a period > 0 s");
  expect_problem("[disturbance]\nwind_speed = 5\nwind_start = 20\n", "3:14",
                 "disturbance.wind_start", "before simulation.duration (20)");
  expect_problem(
      "[disturbance]\npayload_steps = [{ time = 5, load = 200 }, { time = 4, load = 100 }]\n",
      "2:53", "disturbance.payload_steps[1].time", "after the step before (5)");
  expect_problem("[disturbance]\npayload_steps = [{ time = 0, load = 200 }]\n", "2:27",
                 "disturbance.payload_steps[0].time", "a time after 0");
  // Time scales the run cannot honour: a shaper whose last impulse is after the run's end, a
  // gust period shorter than 4 sample intervals, a move that starts after the end.
  expect_problem("[reference]\nkind = \"quintic\"\nshaper = \"zv\"\nshaper_frequency = 1e-9\n",
                 "4:20", "reference.shaper_frequency", "accepted: a frequency above 0.025 Hz");
  expect_problem("[disturbance]\ngust_amplitude = 3\ngust_period = 1e-300\n", "3:15",
                 "disturbance.gust_period", "accepted: a period of at least 0.04 s");
  expect_problem(
      "[reference]\nkind = \"quintic\"\nstart_time = 30\nend_time = 40\nshaper = \"zv\"\n", "3:14",
      "reference.start_time", "the move would never happen");
  // A start past the divergence limit (10 % of l2 = 8.5 m is 0.85 m), unless the check is off.
  expect_problem("[initial]\nq21 = 0.9\n", "2:7", "initial.q21",
                 "a larger simulation.divergence_deflection");
  EXPECT_TRUE(parse_job("[initial]\nq21 = 0.84\n", "job.toml"));
  EXPECT_TRUE(
      parse_job("[initial]\nq21 = 0.9\n[simulation]\ndivergence_deflection = 0\n", "job.toml"));
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// Every example job in assets/jobs parses (the README points users at them).
TEST(JobValidation, EveryExampleJobIsValid) {
  int jobs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(BOOMSIM_SOURCE_DIR "/assets/jobs")) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".toml") || name.ends_with(".expect.toml")) continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    auto job = parse_job(text.str(), name);
    EXPECT_TRUE(job) << job.error().message();
    ++jobs;
  }
  EXPECT_GE(jobs, 9);
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(JobValidation, TheBaselineControllersTakeTheirOwnGainsOnly) {
  auto pd = parse_job("[controller]\nkind = \"pd\"\n", "job.toml");
  ASSERT_TRUE(pd) << pd.error().message();
  const sim::ControllerSettings& c = pd->scenario.controller;
  EXPECT_EQ(c.actuation, sim::Actuation::joints);
  // The fair default: 401 and 40 times the rigid inertia each joint sees at the initial pose.
  const sim::RigidTwoLink rigid(c.model);
  EXPECT_DOUBLE_EQ(c.kp[0], 401 * rigid.G11);
  EXPECT_DOUBLE_EQ(c.kd[1], 40 * rigid.G22);
  auto again = parse_job(resolved_job_toml(*pd), "again.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(*again, *pd);
  auto ct = parse_job("[controller]\nkind = \"computed-torque\"\nkp = [100, 200]\n", "job.toml");
  ASSERT_TRUE(ct) << ct.error().message();
  EXPECT_EQ(ct->scenario.controller.kp[1], 200);
  EXPECT_EQ(ct->scenario.controller.kd[0], 40);
  expect_problem("[controller]\nkind = \"pd\"\nc1 = 5\n", "3:1", "controller.c1", "kp");
  expect_problem("[controller]\nkind = \"computed-torque\"\nki = 5\n", "3:1", "controller.ki",
                 "kp");
  expect_problem("[controller]\nkind = \"pd\"\nactuation = \"full\"\n", "3:13",
                 "controller.actuation", "\"joints\"");
  expect_problem("[controller]\nkind = \"pd\"\nki = 1e6\n", "3:6", "controller.ki",
                 "controller.sample_period > 0");
  expect_problem("[controller]\nkind = \"pd\"\nkp = [0, 1]\n", "3:7", "controller.kp[0]", "> 0");
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(JobValidation, APlatformPathIsCheckedAgainstTheBoomsReachAndItsLimits) {
  const std::string path = "[reference]\nkind = \"platform-path\"\n";
  auto job = parse_job(path +
                           "waypoints = [[4, 10], [6, 11]]\nprofile = \"trapezoid\"\n"
                           "dwell = 2\n[initial]\nplatform = [4, 10]\n",
                       "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  const sim::Scenario& s = job->scenario;
  EXPECT_LT(
      (sim::platform_position(s.vehicle, s.initial.x1[0], s.initial.x1[1]) - Eigen::Vector2d(4, 10))
          .norm(),
      1e-12);
  EXPECT_EQ(s.reference.path()->plan.segments.size(), 1u);
  auto again = parse_job(resolved_job_toml(*job), "again.toml");
  ASSERT_TRUE(again) << again.error().message() << resolved_job_toml(*job);
  EXPECT_EQ(*again, *job);
  // Out of reach (16 m at most), too near a fold (1 m at least), a repeat.
  expect_problem(path + "waypoints = [[4, 10], [12, 12]]\n", "3:23", "reference.waypoints[1]",
                 "outside the reach annulus");
  expect_problem(path + "waypoints = [[4, 10], [15.99, 0]]\n", "3:23", "reference.waypoints[1]",
                 "too near a singular pose");
  expect_problem(path + "waypoints = [[4, 10], [4, 10]]\n", "3:23", "reference.waypoints[1]",
                 "repeats the waypoint");
  expect_problem(path + "waypoints = [[4, 10]]\n", "3:13", "reference.waypoints", "2 to 1000");
  // A waypoint that is not a point says what it holds: a NaN is not "an array of 2".
  expect_problem(path + "waypoints = [[4, 10], [nan, 5]]\n", "3:23", "reference.waypoints[1]",
                 "got [nan, 5] (not a finite number)");
  expect_problem(path + "waypoints = [[4, 10], [2e4, 5]]\n", "3:23", "reference.waypoints[1]",
                 "got [20000, 5]; accepted");
  expect_problem(path + "waypoints = [[4, 10], [1, 2, 3]]\n", "3:23", "reference.waypoints[1]",
                 "got an array of 3");
  // Both ends reachable, the segment passing near the foot where the booms fold.
  expect_problem(path + "waypoints = [[1.5, 1], [-1.5, 1]]\n", "3:24", "reference.waypoints[1]",
                 "passes too near a singular pose");
  // A time law faster than the limits.
  expect_problem(path + "waypoints = [[4, 10], [6, 11]]\nsegment_times = [2]\n", "4:18",
                 "reference.segment_times[0]", "above max_speed = 0.4");
  expect_problem(path +
                     "waypoints = [[4, 10], [6, 11]]\nprofile = \"trapezoid\"\n"
                     "segment_times = [1]\n",
                 "5:18", "reference.segment_times[0]", "too short for a trapezoid");
  expect_problem(path + "waypoints = [[4, 10], [6, 11]]\nsegment_times = [1, 2]\n", "4:17",
                 "reference.segment_times", "an array of 1 durations");
  expect_problem(path + "waypoints = [[4, 10], [6, 11]]\nelbow = \"left\"\n", "4:9",
                 "reference.elbow", "\"up\"");
  expect_problem("[initial]\nplatform = [40, 1]\n", "2:12", "initial.platform", "out of reach");
  expect_problem("[initial]\nplatform = [4, 10]\ntheta1 = 2\n", "2:12", "initial.platform",
                 "either the platform position or the angles");
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(JobValidation, JointRangesAreCheckedAlongThePlatformPath) {
  const auto a = *sim::inverse_kinematics(7.5, 8.5, sim::Elbow::up, {4, 10});
  const auto b = *sim::inverse_kinematics(7.5, 8.5, sim::Elbow::up, {6, 11});
  const double lo = std::min(a[1], b[1]) - 0.01, hi = std::max(a[1], b[1]) + 0.01;
  const std::string path =
      "[reference]\nkind = \"platform-path\"\nwaypoints = [[4, 10], [6, 11]]\n";
  auto job = parse_job(
      "[vehicle]\ntheta2_range = [" + format_number(lo) + ", " + format_number(hi) + "]\n" + path,
      "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  ASSERT_TRUE(job->scenario.joint_ranges.theta2);
  auto again = parse_job(resolved_job_toml(*job), "again.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(*again, *job);
  const double cut = 0.5 * (a[1] + b[1]);  // the segment's far half leaves the range
  const std::string p = only_problem("[vehicle]\ntheta2_range = [" + format_number(lo) + ", " +
                                     format_number(cut) + "]\n" + path);
  EXPECT_NE(p.find("job.toml:5:23: reference.waypoints[1]: the segment from waypoint 0 takes "
                   "theta2 to"),
            std::string::npos)
      << p;
  EXPECT_NE(p.find("outside vehicle.theta2_range"), std::string::npos) << p;
  expect_problem("[vehicle]\ntheta1_range = [2, 1]\n", "2:16", "vehicle.theta1_range", "lo < hi");
  expect_problem("[controller.model]\ntheta1_range = [1, 2]\n", "2:1",
                 "controller.model.theta1_range", "unknown key");
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// Found by the fuzzer: a shaper's damping defaults to boom 2's modal damping, which may be over 1
// (accepted, and read back, while no shaper uses it); "auto" on an undamped mode gave −1e-6.
TEST(JobValidation, AShapersDampingReadsBackAndMustBeBelowOneToShape) {
  auto job = parse_job("[vehicle]\ndamping = 5.02\n[reference]\nkind = \"quintic\"\n", "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  auto again = parse_job(resolved_job_toml(*job), "again.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(*again, *job);
  expect_problem("[vehicle]\ndamping = 5.02\n[reference]\nkind = \"quintic\"\nshaper = \"zv\"\n",
                 "5:10", "reference.shaper_damping", "a damping ratio below 1");
  auto undamped = parse_job(
      "[reference]\nkind = \"quintic\"\nshaper = \"zvd\"\nshaper_frequency = \"auto\"\n"
      "[controller]\nactuation = \"joints\"\n",
      "job.toml");
  ASSERT_TRUE(undamped) << undamped.error().message();
  EXPECT_GE(undamped->scenario.reference.shaping()->damping, 0.0);
  EXPECT_GT(undamped->scenario.reference.shaping()->frequency, 1.0);
  auto back = parse_job(resolved_job_toml(*undamped), "again.toml");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, *undamped);
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// A pose held by cylinders (the geometry of assets/jobs/hydraulic.toml); `cylinder2` replaces
// the second cylinder's table.
std::string hydraulic_job(const std::string& cylinder2 =
                              "base = [-1.2, 0.4]\nrod_end = [1.0, 0.35]\nbore = 0.125\n"
                              "rod = 0.07\nstroke = [1.4, 2.6]\n") {
  return "[vehicle]\nmodel = \"full\"\n"
         "[initial]\ntheta1 = 2.0936372497166453\ntheta2 = 0.42464397030290923\n"
         "[reference]\nkind = \"ramp\"\ntheta1 = 2.0936372497166453\n"
         "theta2 = 0.42464397030290923\ntheta2_rate = 0\n"
         "[controller]\nkind = \"pd\"\n"
         "[actuators]\nkind = \"hydraulic\"\n"
         "[actuators.cylinder1]\nbase = [0.8, -0.6]\nrod_end = [2.5, -0.35]\nbore = 0.16\n"
         "rod = 0.09\nstroke = [2.4, 4.0]\n"
         "[actuators.cylinder2]\n" +
         cylinder2 + "[actuators.hydraulics]\nfriction = { viscous = 2e4 }\n";
}

TEST(JobValidation, AHydraulicJobReadsBackFromItsResolvedJob) {
  auto job = parse_job(hydraulic_job(), "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  EXPECT_EQ(job->scenario.actuators.kind, sim::ActuatorKind::hydraulic);
  EXPECT_EQ(job->scenario.actuators.hydraulic.supply.friction.viscous, 2e4);
  EXPECT_GT(job->scenario.actuators.hydraulic.force_gain[1], 0);  // the default, resolved
  auto again = parse_job(resolved_job_toml(*job), "resolved.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_TRUE(again->scenario == job->scenario);
}

TEST(JobValidation, ACylinderNeedsEveryKeyAndItsStrokeMustHoldThePose) {
  // Line 21 is [actuators.cylinder2]; its table is where the missing key is named.
  expect_problem(hydraulic_job("base = [-1.2, 0.4]\nrod_end = [1.0, 0.35]\nbore = 0.125\n"
                               "stroke = [1.4, 2.6]\n"),
                 "21:1", "actuators.cylinder2.rod: missing", "base, rod_end, bore, rod and stroke");
  // L2 is 2.036 m at this pose: the stroke's own line.
  expect_problem(hydraulic_job("base = [-1.2, 0.4]\nrod_end = [1.0, 0.35]\nbore = 0.125\n"
                               "rod = 0.07\nstroke = [1.4, 2.0]\n"),
                 "26:10", "actuators.cylinder2.stroke: the pin-to-pin length is 2.03",
                 "stroke limits that hold the initial pose");
  // A torque drive's key is no hydraulic drive's.
  std::string torque = hydraulic_job();
  torque.replace(torque.find("kind = \"hydraulic\"\n"), 19,
                 "kind = \"hydraulic\"\ntorque_limit = 1\n");
  expect_problem(torque, "15:1", "actuators.torque_limit: unknown key",
                 "kind, cylinder1, cylinder2, hydraulics");
}

// [initial] deflection = "static": compile writes the booms' static sag at the initial pose (from
// the platform's position here) into the q's, as sim::static_deflection gives it with the torque
// map in force; the resolved job holds the numbers and reads back to them. "static" with a q
// given, a value not accepted, and all six forces (whose modal forces hold the booms too) are
// errors at the key's place.
TEST(JobValidation, AStaticInitialDeflectionIsTheSagAtTheInitialPoseInTheResolvedJob) {
  const std::string head =
      "[vehicle]\nmodel = \"full\"\nmodes = \"clamped-free\"\nEI1 = 2e7\nEI2 = 5e6\n"
      "[controller]\nkind = \"pd\"\n[initial]\nplatform = [4, 10]\n";
  auto job = parse_job(head + "deflection = \"static\"\n", "job.toml");
  ASSERT_TRUE(job) << job.error().message();
  const sim::Vector6& x1 = job->scenario.initial.x1;
  sim::Vector6 straight = x1;
  straight.tail<4>().setZero();
  const sim::Vector6 expected = sim::static_deflection(job->scenario.vehicle, straight, true);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(x1[i], expected[i]) << i;
  EXPECT_LT(x1[4] + x1[5], -0.05) << "boom 2 sags under its weight and the load";
  const std::string resolved = resolved_job_toml(*job);
  EXPECT_EQ(resolved.find("\ndeflection ="), std::string::npos) << resolved;
  auto again = parse_job(resolved, "resolved.toml");
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(again->scenario.initial.x1, x1);
  expect_problem(head + "deflection = \"static\"\nq11 = 0.01\n", "10:14", "initial.deflection",
                 "either the static sag or the modal coordinates");
  expect_problem(head + "deflection = \"bent\"\n", "10:14", "initial.deflection",
                 "one of \"zero\", \"static\"");
  expect_problem("[initial]\ndeflection = \"static\"\n", "2:14", "initial.deflection",
                 "controller.actuation = \"joints\"");
}

}  // namespace
}  // namespace boomsim::server
