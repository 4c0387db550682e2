// glibc's malloc tuned for the drawing commands. MathGL draws on a canvas of 62 MB per drawing
// thread (1600x1000 pixels, five buffers) and allocates about 11 MB more for every figure; with
// glibc's defaults each figure's blocks go back to the kernel when it is done and come back as
// fresh pages for the next, and each fresh 4 kB page costs a fault (48,000 for the six paper
// figures, a fifth of their CPU time). The drawing commands therefore run with
//   glibc.malloc.hugetlb=1            2 MB transparent huge pages for large blocks (where the
//                                     kernel hands them out on request)
//   glibc.malloc.mmap_threshold=32M   blocks up to 32 MiB from the heap, not a mapping each
//   glibc.malloc.trim_threshold=1G    freed memory kept for the next figure, not given back
//   glibc.malloc.top_pad=64M          the heap grown 64 MiB at a time
// glibc reads GLIBC_TUNABLES once, before main (mallopt has no hugetlb), so such a command starts
// itself again with them: the same process (pid), arguments and environment but those settings.
// README, "Speed", has the figures.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace boomsim::server {

// What GLIBC_TUNABLES should be for `command` (the first argument), given its value now (null:
// unset), BOOMSIM_TUNE_MALLOC (null: unset; "0" leaves malloc as glibc has it) and the kernel's
// /sys/kernel/mm/transparent_hugepage/enabled text ("always [madvise] never"): each setting
// above that the user's value does not name, after it. nullopt where nothing changes: a command
// that draws nothing, BOOMSIM_TUNE_MALLOC=0, or every setting named already.
std::optional<std::string> drawing_tunables(std::string_view command, const char* tunables,
                                            const char* tune_malloc, std::string_view thp_enabled);

// boomsim's first step: where drawing_tunables changes GLIBC_TUNABLES, this program starts again
// with it (execv of /proc/self/exe); returns where it does not, or where that fails (the command
// then runs as it is). Never in a set-user-ID process (glibc drops the settings there).
void restart_for_drawing(int argc, char** argv);

}  // namespace boomsim::server
