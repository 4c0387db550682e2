// POSIX access ACLs written as the kernel reads them (system.posix_acl_access): a version, then
// entries sorted by tag and id. No library: the format is the kernel's stable interface.
#include "server/daemon/owner_access.h"

#include <fcntl.h>
#include <linux/posix_acl.h>
#include <linux/posix_acl_xattr.h>
#include <sys/stat.h>
#include <sys/xattr.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace boomsim::server {
namespace fs = std::filesystem;
namespace {

// r, r-x or rw-, rwx as ACL permission bits.
constexpr unsigned short kRead = 4, kWrite = 2, kExecute = 1;
constexpr unsigned kNoId = static_cast<unsigned>(ACL_UNDEFINED_ID);

tl::expected<void, std::string> set_acl(int fd, const fs::path& path, bool folder, long owner,
                                        bool group_read) {
  const unsigned short read = folder ? kRead | kExecute : kRead;
  const unsigned short own = folder ? kRead | kWrite | kExecute : kRead | kWrite;
  struct Entry {
    unsigned short tag, perm;
    unsigned id;
  };
  std::vector<Entry> entries = {{ACL_USER_OBJ, own, kNoId}};
  const bool other_owner = owner >= 0 && static_cast<uid_t>(owner) != geteuid();
  if (other_owner) entries.push_back({ACL_USER, read, static_cast<unsigned>(owner)});
  entries.push_back({ACL_GROUP_OBJ, static_cast<unsigned short>(group_read ? read : 0), kNoId});
  if (other_owner) entries.push_back({ACL_MASK, read, kNoId});
  entries.push_back({ACL_OTHER, 0, kNoId});
  std::vector<unsigned char> bytes(sizeof(posix_acl_xattr_header) +
                                   entries.size() * sizeof(posix_acl_xattr_entry));
  posix_acl_xattr_header header{};
  header.a_version = POSIX_ACL_XATTR_VERSION;  // little-endian on every target boomsim builds for
  std::memcpy(bytes.data(), &header, sizeof header);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    posix_acl_xattr_entry e{};
    e.e_tag = entries[i].tag;
    e.e_perm = entries[i].perm;
    e.e_id = entries[i].id;
    std::memcpy(bytes.data() + sizeof header + i * sizeof e, &e, sizeof e);
  }
  if (!other_owner) {
    // Mode bits say it all: no ACL entry is needed.
    const mode_t mode = folder ? (group_read ? 0750 : 0700) : (group_read ? 0640 : 0600);
    if (fchmod(fd, mode) == 0) return {};
  } else if (fsetxattr(fd, "system.posix_acl_access", bytes.data(), bytes.size(), 0) == 0) {
    return {};
  }
  return tl::unexpected("cannot set who may read " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

tl::expected<void, std::string> grant_owner_read(const fs::path& path, long owner,
                                                 bool group_read) {
  const int fd = open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return tl::unexpected("cannot open " + path.string() + ": " + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !(S_ISDIR(st.st_mode) || S_ISREG(st.st_mode))) {
    close(fd);
    return tl::unexpected(path.string() + " is neither a file nor a folder");
  }
  auto set = set_acl(fd, path, S_ISDIR(st.st_mode), owner, group_read);
  close(fd);
  if (!set || !S_ISDIR(st.st_mode)) return set;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (auto r = grant_owner_read(e.path(), owner, group_read); !r) return r;
  }
  if (ec) return tl::unexpected("cannot list " + path.string() + ": " + ec.message());
  return {};
}

bool supports_acls(const fs::path& folder) {
  // Reading the ACL of a folder that has none: ENODATA where ACLs are supported.
  char buffer[256];
  return getxattr(folder.c_str(), "system.posix_acl_access", buffer, sizeof buffer) >= 0 ||
         errno == ENODATA;
}

}  // namespace boomsim::server
