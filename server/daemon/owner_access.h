// Results readable by the job's owner in a shared spool: the daemon's user owns every file (so no
// user can write them), and one POSIX ACL entry lets the job's owner read them (see SpoolAccess).
#pragma once

#include <filesystem>
#include <string>

#include <tl/expected.hpp>

namespace boomsim::server {

// Sets `path` (a file or a folder, never followed if a link) to be read by the daemon's user,
// by `owner` (a uid) and, with `group_read`, by the file's group; nobody may write it but the
// daemon's user. A folder's entries are set the same way, recursively. An error names the file
// (EOPNOTSUPP: the file system has no ACLs).
tl::expected<void, std::string> grant_owner_read(const std::filesystem::path& path, long owner,
                                                 bool group_read);

// Whether the file system of `folder` takes ACLs (a shared spool needs them unless results are
// shared with the whole group).
bool supports_acls(const std::filesystem::path& folder);

}  // namespace boomsim::server
