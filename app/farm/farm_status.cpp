#include "app/farm/farm_status.h"

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/farm/slurm.h"

namespace stoke::farm {
namespace {

bool isQueuedPending(const std::string& s)
{
    return s == "PENDING" || s == "REQUEUED" || s == "REQUEUE_HOLD" || s == "RESV_DEL_HOLD";
}
bool isQueuedRunning(const std::string& s)
{
    static const std::set<std::string> running = {"RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED",
                                                  "STOPPED", "RESIZING", "SIGNALING", "STAGE_OUT"};
    return running.count(s) > 0;
}

// Reads DIR/farm/state/<job>_<task>.exit: the status, or -1 when there is none.
int recordedExit(const std::string& path)
{
    std::ifstream in(path);
    int rc = -1;
    if (in >> rc) return rc;
    return -1;
}

}  // namespace

int JobStatus::count(TaskState s) const
{
    int n = 0;
    for (const TaskStatus& t : tasks) n += t.state == s ? 1 : 0;
    return n;
}

std::vector<int> JobStatus::failedTasks() const
{
    std::vector<int> out;
    for (const TaskStatus& t : tasks)
        if (t.state == TaskState::Failed && t.retriedIn.empty()) out.push_back(t.task);
    return out;
}

int JobStatus::unresolved() const
{
    int n = 0;
    for (const TaskStatus& t : tasks)
        n += (t.state == TaskState::Failed || t.state == TaskState::Blocked) && t.retriedIn.empty() ? 1 : 0;
    return n;
}

const char* stateName(TaskState s)
{
    switch (s) {
    case TaskState::Pending: return "pending";
    case TaskState::Running: return "running";
    case TaskState::Done: return "done";
    case TaskState::Failed: return "failed";
    case TaskState::Blocked: return "blocked";
    }
    return "?";
}

JobStatus queryJobStatus(const JobRecord& record)
{
    JobStatus st;
    st.record = record;
    const auto queued = queuedTasks(record.jobId);
    std::map<int, SlurmTaskState> accounted;
    bool askedAccounting = false;
    for (int task : record.tasks) {
        TaskStatus t;
        t.task = task;
        t.label = task >= 1 && size_t(task) <= record.taskLabels.size() ? record.taskLabels[size_t(task - 1)] : "";
        t.log = taskLogPath(record, task);
        const int rc = recordedExit(taskExitPath(record, task));
        const auto q = queued.find(task);
        if (rc >= 0) {
            t.state = rc == 0 ? TaskState::Done : TaskState::Failed;
            t.detail = "exit status " + std::to_string(rc);
        } else if (q != queued.end() && isQueuedPending(q->second.state)) {
            const bool never = q->second.reason.find("DependencyNeverSatisfied") != std::string::npos;
            t.state = never ? TaskState::Blocked : TaskState::Pending;
            t.detail =
                never ? "will not run: the task it depends on failed (DependencyNeverSatisfied)" : q->second.reason;
        } else if (q != queued.end() && isQueuedRunning(q->second.state)) {
            t.state = TaskState::Running;
            t.detail = q->second.state;
        } else {
            if (!askedAccounting) {
                accounted = accountedTasks(record.jobId);
                askedAccounting = true;
            }
            const auto a = accounted.find(task);
            if (a != accounted.end() && a->second.state == "COMPLETED") {
                t.state = TaskState::Done;
                t.detail = "COMPLETED";
            } else if (a != accounted.end() && isQueuedPending(a->second.state)) {
                t.state = TaskState::Pending;
                t.detail = a->second.state;
            } else if (a != accounted.end() && isQueuedRunning(a->second.state)) {
                t.state = TaskState::Running;
                t.detail = a->second.state;
            } else {
                t.state = TaskState::Failed;
                t.detail = a != accounted.end() ? a->second.state + ", " + a->second.reason
                                                 : "ended without recording an exit status (cancelled, timed out or "
                                                   "killed with its node?)";
            }
        }
        if (t.state == TaskState::Failed || t.state == TaskState::Blocked) {
            const auto again = record.retriedIn.find(task);
            if (again != record.retriedIn.end()) t.retriedIn = again->second;
        }
        st.tasks.push_back(t);
    }
    return st;
}

std::string formatJobStatus(const JobStatus& s)
{
    std::ostringstream o;
    const JobRecord& r = s.record;
    o << "job " << r.jobId << ": " << r.title;
    if (!r.retryOf.empty()) o << " (retry of job " << r.retryOf << ")";
    o << "\n";
    o << "  " << s.tasks.size() << " task" << (s.tasks.size() == 1 ? "" : "s") << ": " << s.count(TaskState::Pending)
      << " pending, " << s.count(TaskState::Running) << " running, " << s.count(TaskState::Done) << " done, "
      << s.count(TaskState::Failed) << " failed";
    if (s.count(TaskState::Blocked) > 0) o << ", " << s.count(TaskState::Blocked) << " blocked";
    o << "\n";
    for (const TaskStatus& t : s.tasks) {
        if (t.state == TaskState::Done) continue;
        o << "  task " << t.task;
        if (!t.label.empty()) o << " (" << t.label << ")";
        o << ": " << stateName(t.state);
        if (!t.detail.empty()) o << " (" << t.detail << ")";
        if (t.state != TaskState::Pending) o << ", log " << t.log;
        if (!t.retriedIn.empty()) o << "; resubmitted as job " << t.retriedIn;
        o << "\n";
    }
    if (!r.thenRenderJob.empty()) o << "  its renders: job " << r.thenRenderJob << "\n";
    if (!s.failedTasks().empty()) o << "  resubmit the failed tasks with: stoke farm retry " << r.jobId << "\n";
    return o.str();
}

std::string jobStatusJson(const JobStatus& s)
{
    nlohmann::ordered_json j;
    j["job_id"] = s.record.jobId;
    j["kind"] = s.record.kind;
    j["title"] = s.record.title;
    for (TaskState k : {TaskState::Pending, TaskState::Running, TaskState::Done, TaskState::Failed, TaskState::Blocked})
        j[stateName(k)] = s.count(k);
    j["tasks"] = nlohmann::ordered_json::array();
    for (const TaskStatus& t : s.tasks)
        j["tasks"].push_back({{"task", t.task},
                              {"state", stateName(t.state)},
                              {"detail", t.detail},
                              {"label", t.label},
                              {"log", t.log},
                              {"retried_in", t.retriedIn}});
    if (!s.record.thenRenderJob.empty()) j["then_render_job"] = s.record.thenRenderJob;
    return j.dump(2);
}

}  // namespace stoke::farm
