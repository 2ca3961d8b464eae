// The Slurm client calls: sbatch --parsable to submit, squeue (and sacct where accounting is on)
// to read the state of each array task, scancel to drop tasks that can no longer run. Each runs
// through runProcess (an argument vector, no shell). See https://slurm.schedmd.com/squeue.html,
// https://slurm.schedmd.com/sacct.html.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace stoke::farm {

// sbatch --parsable ARGS... SCRIPT; returns the job id. Throws UsageError when sbatch is not on PATH
// and IoError with sbatch's message when it refuses.
std::string submitBatch(const std::string& scriptPath, const std::vector<std::string>& args);

struct SlurmTaskState {
    std::string state;   // PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
    std::string reason;  // squeue's reason (Dependency, DependencyNeverSatisfied, ...) or sacct's exit code
};

// The tasks of the array job that the controller still holds (pending, running, finishing), by
// task id: squeue -r -h -j JOB. A job the controller no longer knows gives an empty map.
std::map<int, SlurmTaskState> queuedTasks(const std::string& jobId);

// The tasks accounting knows (sacct -X -P -n -j JOB): empty where accounting is off.
std::map<int, SlurmTaskState> accountedTasks(const std::string& jobId);

// scancel JOB_T for each task; tasks already gone are not an error.
void cancelTasks(const std::string& jobId, const std::vector<int>& tasks);

// "3,5,7-9" for the tasks (sorted), as --array takes it.
std::string arraySpec(std::vector<int> tasks);

}  // namespace stoke::farm
