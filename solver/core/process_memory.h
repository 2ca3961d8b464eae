// The process's peak resident memory, for stoke bench's bytes per cell and stats.jsonl's
// peak_rss_mb: /proc's VmHWM, which writing "5" to clear_refs resets (Linux 4.0+) so that one run
// can report its own peak; getrusage's lifetime peak where /proc is not there.
#pragma once

#include <fstream>
#include <string>

#include <malloc.h>
#include <sys/resource.h>

namespace stoke {

inline void resetPeakRss()
{
    // Freed heap the allocator still holds counts as resident: hand it back first, so that a run
    // is not charged with the pages an earlier run freed.
    malloc_trim(0);
    std::ofstream os("/proc/self/clear_refs");
    os << "5";
}

// MB (2^20 bytes).
inline double peakRssMb()
{
    std::ifstream is("/proc/self/status");
    std::string line;
    while (std::getline(is, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace stoke
