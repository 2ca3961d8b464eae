// The state of each task of a job stoke farm submitted, from what outlives Slurm's memory first
// (the exit status the task recorded), then the controller's queue (squeue), then accounting
// (sacct, where it is on). A task that left the queue without recording its exit status was
// killed (cancelled, timed out, its node failed) and counts as failed.
#pragma once

#include <string>
#include <vector>

#include "app/farm/job_record.h"

namespace stoke::farm {

enum class TaskState { Pending, Running, Done, Failed, Blocked };

struct TaskStatus {
    int task = 0;
    TaskState state = TaskState::Pending;
    std::string detail;  // "exit status 1", squeue's reason, sacct's state
    std::string label;   // what the task does ("frames 3-4", a variant's name)
    std::string log;     // its log file
    std::string retriedIn;  // failed or blocked, and resubmitted by `stoke farm retry` as this job
};

struct JobStatus {
    JobRecord record;
    std::vector<TaskStatus> tasks;
    int count(TaskState s) const;
    bool finished() const { return count(TaskState::Pending) == 0 && count(TaskState::Running) == 0; }
    // Failed tasks not yet resubmitted: what `stoke farm retry` resubmits.
    std::vector<int> failedTasks() const;
    // Failed or blocked tasks not yet resubmitted.
    int unresolved() const;
};

JobStatus queryJobStatus(const JobRecord& record);

const char* stateName(TaskState s);

// The summary `stoke farm status` prints: counts, then a line per task not done, failures with
// their logs.
std::string formatJobStatus(const JobStatus& status);
// The same as JSON (one object).
std::string jobStatusJson(const JobStatus& status);

}  // namespace stoke::farm
