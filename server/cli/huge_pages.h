// Transparent huge pages for the drawing commands. MathGL draws on a canvas of 62 MB per drawing
// thread (1600x1000 pixels, five buffers) that it touches whole for every figure, and each 4 kB
// page of fresh memory costs the kernel a fault: 48,000 of them for the six paper figures, a
// fifth of their CPU time. glibc's malloc asks the kernel for 2 MB pages for its large blocks
// only when the process starts with GLIBC_TUNABLES=glibc.malloc.hugetlb=1 (it reads the setting
// once, before main), so a command that draws starts itself again with it: the same process
// (pid), arguments and environment but that one setting. README, "Speed", has the figures.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace boomsim::server {

// What GLIBC_TUNABLES should be for `command` (the first argument), given its value now (null:
// unset) and the kernel's /sys/kernel/mm/transparent_hugepage/enabled text ("always [madvise]
// never"): nullopt where it stays as it is: a command that draws nothing, a user who chose
// glibc.malloc.hugetlb already (=0 turns this off), a kernel that gives no huge pages on request.
std::optional<std::string> huge_page_tunables(std::string_view command, const char* tunables,
                                              std::string_view thp_enabled);

// boomsim's first step: where huge_page_tunables changes GLIBC_TUNABLES, this program starts
// again with it (execv of /proc/self/exe); returns where it does not, or where that fails (the
// command then runs as it is). Never in a set-user-ID process (glibc drops the setting there).
void restart_with_huge_pages(int argc, char** argv);

}  // namespace boomsim::server
