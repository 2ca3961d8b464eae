// squeue and sacct print one line per task with -r / -X; the fields are separated by '|' (squeue -o,
// sacct -P), and a task is "JOB_TASK" in the first field.
#include "app/farm/slurm.h"

#include <algorithm>
#include <sstream>

#include "app/farm/process.h"
#include "render/render_job.h"
#include "solver/core/errors.h"

namespace stoke::farm {
namespace {

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    size_t a = 0;
    while (a < s.size() && s[a] == ' ') ++a;
    return s.substr(a);
}

std::vector<std::string> fields(const std::string& line)
{
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, '|')) out.push_back(trimmed(f));
    return out;
}

// The task of "JOB_TASK" when JOB is the job asked for; -1 for anything else ("JOB_[2-4]" ranges
// that were not expanded, steps, other jobs).
int taskOf(const std::string& id, const std::string& jobId)
{
    const std::string prefix = jobId + "_";
    if (id.rfind(prefix, 0) != 0) return -1;
    const std::string t = id.substr(prefix.size());
    if (t.empty() || !std::all_of(t.begin(), t.end(), ::isdigit) || t.size() > 9) return -1;
    return std::stoi(t);
}

std::string firstLine(const std::string& text)
{
    const std::string t = trimmed(text);
    const size_t nl = t.find('\n');
    return nl == std::string::npos ? t : t.substr(0, nl);
}

}  // namespace

std::string submitBatch(const std::string& scriptPath, const std::vector<std::string>& args)
{
    std::vector<std::string> argv = {requireSlurmProgram("sbatch"), "--parsable"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.push_back(scriptPath);
    const ProcessResult r = runProcess(argv);
    if (r.exitCode != 0)
        throw IoError("sbatch refused " + scriptPath + ": " + trimmed(r.err.empty() ? r.out : r.err));
    // --parsable prints "JOBID" or "JOBID;CLUSTER".
    std::string id = firstLine(r.out);
    id = id.substr(0, id.find(';'));
    if (id.empty() || !std::all_of(id.begin(), id.end(), ::isdigit))
        throw IoError("sbatch printed no job id for " + scriptPath + ": \"" + trimmed(r.out) + "\"");
    return id;
}

std::map<int, SlurmTaskState> queuedTasks(const std::string& jobId)
{
    const ProcessResult r =
        runProcess({requireSlurmProgram("squeue"), "-r", "-h", "-j", jobId, "-o", "%i|%T|%r"});
    std::map<int, SlurmTaskState> out;
    if (r.exitCode != 0) {
        // A job that has left the controller's memory (MinJobAge) is "Invalid job id".
        if (r.err.find("Invalid job id") != std::string::npos) return out;
        throw IoError("squeue -j " + jobId + " failed: " + trimmed(r.err));
    }
    std::stringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
        const std::vector<std::string> f = fields(line);
        if (f.size() < 3) continue;
        const int t = taskOf(f[0], jobId);
        if (t >= 0) out[t] = {f[1], f[2]};
    }
    return out;
}

std::map<int, SlurmTaskState> accountedTasks(const std::string& jobId)
{
    std::map<int, SlurmTaskState> out;
    const std::string sacct = findOnPath("sacct");
    if (sacct.empty()) return out;
    const ProcessResult r =
        runProcess({sacct, "-j", jobId, "-X", "-P", "-n", "--format=JobID,State,ExitCode"});
    if (r.exitCode != 0) return out;  // accounting off: "Slurm accounting storage is disabled"
    std::stringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
        const std::vector<std::string> f = fields(line);
        if (f.size() < 3) continue;
        const int t = taskOf(f[0], jobId);
        // "CANCELLED by 0" -> CANCELLED
        if (t >= 0) out[t] = {f[1].substr(0, f[1].find(' ')), "exit code " + f[2]};
    }
    return out;
}

void cancelTasks(const std::string& jobId, const std::vector<int>& tasks)
{
    if (tasks.empty()) return;
    std::vector<std::string> argv = {requireSlurmProgram("scancel")};
    for (int t : tasks) argv.push_back(jobId + "_" + std::to_string(t));
    runProcess(argv);  // a task that already ended is not an error worth stopping for
}

std::string arraySpec(std::vector<int> tasks)
{
    std::sort(tasks.begin(), tasks.end());
    tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
    std::string out;
    for (size_t i = 0; i < tasks.size();) {
        size_t j = i;
        while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
        out += (out.empty() ? "" : ",") + std::to_string(tasks[i]);
        if (j > i) out += "-" + std::to_string(tasks[j]);
        i = j + 1;
    }
    return out;
}

}  // namespace stoke::farm
