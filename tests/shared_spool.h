// A spool several users share, as boomsimd keeps it once it serves it with `group = ...` (the
// README's "A spool several users share"): what the daemon's test and the package's test check.
#pragma once

#include <sys/stat.h>

#include <filesystem>
#include <utility>

#include <gtest/gtest.h>

namespace boomsim::testing {

// Each of the spool's folders has its mode and the group.
inline void expect_shared_spool_folders(const std::filesystem::path& spool, gid_t group) {
  for (const auto& [sub, mode] : {std::pair{"", 02750u},
                                  {"tmp", 03770u},
                                  {"new", 03770u},
                                  {"cancel", 03770u},
                                  {"jobs", 02750u}}) {
    struct stat st {};
    ASSERT_EQ(lstat((spool / sub).c_str(), &st), 0) << sub;
    EXPECT_EQ(st.st_mode & 07777, mode) << sub;
    EXPECT_EQ(st.st_gid, group) << sub;
  }
}

}  // namespace boomsim::testing
