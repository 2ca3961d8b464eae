// Running the Slurm client programs (sbatch, squeue, sacct, scancel) from stoke: an argument vector
// started with posix_spawn, never a shell, so that a scene path with spaces or quotes stays one
// argument; stdout and stderr are captured whole.
#pragma once

#include <string>
#include <vector>

namespace stoke::farm {

struct ProcessResult {
    int exitCode = -1;   // the program's exit status; -1 when it was killed by a signal
    std::string out, err;
};

// Runs argv[0] (a path, or a name looked up on PATH) with stdin from /dev/null and waits for it.
// Throws IoError when it cannot be started.
ProcessResult runProcess(const std::vector<std::string>& argv);

// The Slurm client `program` on PATH, or throws UsageError: "sbatch not found on PATH: is this a
// Slurm submit host?".
std::string requireSlurmProgram(const std::string& program);

}  // namespace stoke::farm
