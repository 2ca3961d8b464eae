// The Slurm batch scripts `stoke farm` submits, generated as text: one job array whose task
// SLURM_ARRAY_TASK_ID (1..N) picks its share of the work, `#SBATCH` directives for the array, the
// partition and the log (DIR/farm/logs/%A_%a.log, stdout and stderr together), then the stoke
// command as a bash array of single-quoted words. Each task records its exit status in
// DIR/farm/state/<job>_<task>.exit (written to a temporary name and renamed), which is how
// `stoke farm status` tells done from failed after Slurm has forgotten the job. See
// https://slurm.schedmd.com/sbatch.html and https://slurm.schedmd.com/job_array.html.
#pragma once

#include <string>
#include <vector>

namespace stoke::farm {

// What the studio's cluster needs in every script.
struct SlurmOptions {
    std::string partition;               // --partition; empty: the cluster's default
    std::string jobName;                 // --job-name
    std::string timeLimit;               // --time (e.g. 2:00:00); empty: the partition's default
    int cpusPerTask = 0;                 // --cpus-per-task; 0: Slurm's default (1); stoke uses this many threads
    std::vector<std::string> sbatchArgs; // extra directives, e.g. --mem=16G, --account=fx
    std::vector<std::string> setup;      // shell lines run first in each task (module load ..., export ...)
};

struct ArrayScript {
    std::string title;                   // the script's first comment line
    SlurmOptions slurm;
    int taskCount = 1;                   // tasks 1..taskCount
    std::string logPattern;              // absolute, with %A (job) and %a (task)
    std::string stateDir;                // absolute: where each task writes <job>_<task>.exit
    std::string body;                    // bash that sets the array `cmd` from $task
};

// The whole script text.
std::string batchScriptText(const ArrayScript& script);

// A word for bash: unchanged when it is plain, else in single quotes.
std::string shellQuote(const std::string& word);

// Frames A..B in chunks of `chunk`: the number of tasks, and task t's frames (t from 1).
int chunkCount(int firstFrame, int lastFrame, int chunk);
std::pair<int, int> chunkFrames(int firstFrame, int lastFrame, int chunk, int task);

// The body of a render task: frames A + (task-1) chunk onwards, rendered by `stoke render` with
// --skip-existing (so that a retry redoes only what is missing) and --no-flipbook (the tasks of one
// sequence would each make a partial one). `renderArgs` come after the scene: --cache, --out, --spp...
std::string renderTaskBody(const std::string& stoke, const std::string& scene,
                           const std::vector<std::string>& renderArgs, int firstFrame, int lastFrame, int chunk);

// The body of a wedge task: task t runs `stoke <verb> scenes[t-1] <args...> <dirFlag> dirs[t-1]`
// (verb sim with --out, or render with --cache and --skip-existing). With `resumeNames` (the
// scenes' names) a task whose DIR/checkpoint/<name>.ckpt exists continues from it (--resume), so a
// retried simulation keeps the frames it had finished.
std::string wedgeTaskBody(const std::string& stoke, const std::string& verb, const std::vector<std::string>& scenes,
                          const std::string& dirFlag, const std::vector<std::string>& dirs,
                          const std::vector<std::string>& extraArgs, const std::vector<std::string>& resumeNames = {});

}  // namespace stoke::farm
