// What `stoke farm` remembers of each job it submitted, so that `stoke farm status JOBID` and
// `stoke farm retry JOBID` work after Slurm has forgotten the job: the script, the tasks and what
// each does, the log and exit-status folders. Kept as JSON beside the outputs
// (DIR/farm/jobs/<JOBID>.json) and copied into the user's job registry (STOKE_FARM_JOBS, else
// $XDG_STATE_HOME/stoke/farm-jobs, else ~/.local/state/stoke/farm-jobs), where JOBID alone finds it.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace stoke::farm {

struct JobRecord {
    std::string jobId;
    std::string kind;                     // "render", "wedge-sim" or "wedge-render"
    std::string title;                    // one line for people: "render plume frames 1-8, 2 per task"
    std::string scriptPath;               // the batch script (absolute)
    std::string farmDir;                  // DIR/farm (absolute): jobs/, logs/, state/
    std::string logPattern;               // DIR/farm/logs/%A_%a.log
    std::vector<int> tasks;               // the array tasks this submission runs
    std::vector<std::string> taskLabels;  // what task t does, at t-1, for every task of the script
    std::string dependency;               // the --dependency it was submitted with, if any
    std::string thenRenderJob;            // wedge-sim with --then-render: the render job's id
    std::string retryOf;                  // the job this one retries, if any
    std::map<int, std::string> retriedIn; // task -> the job that resubmitted it (stoke farm retry)
    std::string submittedAt;              // ISO 8601, local time
};

// The registry folder (see above).
std::string jobRegistryDir();

// DIR/farm/jobs/<id>.json and the registry copy, each written atomically. Throws IoError.
void saveJobRecord(const JobRecord& record);

// The record of `jobId`: DIR/farm/jobs/<id>.json under `farmDir` when given, else the registry's.
// Throws UsageError naming where it looked.
JobRecord loadJobRecord(const std::string& jobId, const std::string& farmDir);

// The log of task `task`: the pattern with %A and %a filled in.
std::string taskLogPath(const JobRecord& record, int task);
// DIR/farm/state/<job>_<task>.exit
std::string taskExitPath(const JobRecord& record, int task);

}  // namespace stoke::farm
