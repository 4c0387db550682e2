// Tests server/cli/command_line.cc: options, flags and positionals; checked numbers refuse what
// they do not accept, naming the option.
#include "server/base/command_line.h"

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

TEST(CommandLine, SplitsPositionalsOptionsAndFlags) {
  const CommandLine cl =
      parse_command_line({"job.toml", "--out", "dir", "--json"}, {"--out"}, {"--json"});
  EXPECT_EQ(cl.positional, std::vector<std::string>{"job.toml"});
  EXPECT_EQ(cl.get("--out"), "dir");
  EXPECT_TRUE(cl.has("--json"));
  EXPECT_THROW(parse_command_line({"--bogus"}, {"--out"}), UsageError);
  EXPECT_THROW(parse_command_line({"--out"}, {"--out"}), UsageError);
}

TEST(CommandLine, IntegersAreWholeNumbersInRange) {
  EXPECT_EQ(parse_integer("4", 0, 256), 4);
  EXPECT_EQ(parse_integer("0", 0, 256), 0);
  for (const char* bad : {"", "-1", "257", "2.5", "3x", " 3", "0x10", "many"}) {
    EXPECT_FALSE(parse_integer(bad, 0, 256)) << bad;
  }
  const CommandLine cl = parse_command_line({"--workers", "2.5"}, {"--workers"});
  try {
    integer_option(cl, "--workers", 0, 256);
    ADD_FAILURE() << "2.5 workers accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.message, "--workers: expected a whole number from 0 to 256, got '2.5'");
  }
  EXPECT_FALSE(integer_option(parse_command_line({}, {"--workers"}), "--workers", 0, 256));
}

TEST(CommandLine, NumbersAreFiniteAndInRange) {
  auto value = [](const std::string& text) {
    return number_option(parse_command_line({"--timeout", text}, {"--timeout"}), "--timeout", 0,
                         1e9);
  };
  EXPECT_EQ(value("0.2"), 0.2);
  for (const char* bad : {"-1", "inf", "nan", "1e10", "1s", ""}) {
    EXPECT_THROW(value(bad), UsageError) << bad;
  }
}

}  // namespace
}  // namespace boomsim::server
