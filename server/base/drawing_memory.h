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
// itself again with them (the same process: pid, arguments, open files), and once restarted
// puts the user's own GLIBC_TUNABLES back, so that what it starts (sbatch, a worker) gets the
// user's environment, not the tuning. README, "Speed", has the figures.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace boomsim::server {

// Whether `args` (the command line less the program) will draw: run (unless --only names
// neither figures, video nor report), figures, report, linearize, stability, study run, resume,
// report and run-task, and a study's plug-in variant; never --help.
bool command_draws(const std::vector<std::string_view>& args);

// What GLIBC_TUNABLES should be for a command that draws, given its value now (null: unset),
// BOOMSIM_TUNE_MALLOC (null: unset; "0" leaves malloc as glibc has it) and the kernel's
// /sys/kernel/mm/transparent_hugepage/enabled text ("always [madvise] never"): each setting
// above that the user's value does not name, after it. nullopt where nothing changes
// (BOOMSIM_TUNE_MALLOC=0, or every setting named already).
std::optional<std::string> drawing_tunables(const char* tunables, const char* tune_malloc,
                                            std::string_view thp_enabled);

// boomsim's first step, before any thread: where the command draws and drawing_tunables changes
// GLIBC_TUNABLES, this program starts again with it; once restarted, it puts the user's value
// back. Returns where nothing changes, or where the restart fails (the command then runs as it
// is, the environment as it was). Never in a set-user-ID process (glibc drops the settings).
void restart_for_drawing(int argc, char** argv);

// The GLIBC_TUNABLES this process's malloc runs with (nullopt: none): the manifest's record.
std::optional<std::string> glibc_tunables_in_effect();

}  // namespace boomsim::server
