#include "app/farm/job_record.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"

namespace stoke::farm {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

Json toJson(const JobRecord& r)
{
    Json j{{"job_id", r.jobId},           {"kind", r.kind},
                {"title", r.title},            {"script", r.scriptPath},
                {"farm_dir", r.farmDir},       {"log_pattern", r.logPattern},
                {"tasks", r.tasks},            {"task_labels", r.taskLabels},
                {"dependency", r.dependency},  {"then_render_job", r.thenRenderJob},
                {"retry_of", r.retryOf},       {"submitted_at", r.submittedAt}};
    Json retried = Json::object();
    for (const auto& [task, job] : r.retriedIn) retried[std::to_string(task)] = job;
    j["retried_in"] = retried;
    return j;
}

JobRecord fromJson(const Json& j, const std::string& path)
{
    try {
        JobRecord r;
        r.jobId = j.at("job_id").get<std::string>();
        r.kind = j.at("kind").get<std::string>();
        r.title = j.at("title").get<std::string>();
        r.scriptPath = j.at("script").get<std::string>();
        r.farmDir = j.at("farm_dir").get<std::string>();
        r.logPattern = j.at("log_pattern").get<std::string>();
        r.tasks = j.at("tasks").get<std::vector<int>>();
        r.taskLabels = j.at("task_labels").get<std::vector<std::string>>();
        r.dependency = j.value("dependency", "");
        r.thenRenderJob = j.value("then_render_job", "");
        r.retryOf = j.value("retry_of", "");
        r.submittedAt = j.value("submitted_at", "");
        if (j.contains("retried_in"))
            for (auto it = j["retried_in"].begin(); it != j["retried_in"].end(); ++it)
                r.retriedIn[std::stoi(it.key())] = it.value().get<std::string>();
        return r;
    } catch (const nlohmann::json::exception& e) {
        throw IoError(path + ": not a stoke farm job record: " + e.what());
    }
}

void writeJson(const std::string& path, const Json& j)
{
    makeDirectories(fs::path(path).parent_path().string());
    writeTextFileAtomically(path, j.dump(2) + "\n");
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to)
{
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
        s.replace(p, from.size(), to);
    return s;
}

}  // namespace

std::string jobRegistryDir()
{
    if (const char* d = std::getenv("STOKE_FARM_JOBS"); d && *d) return d;
    if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) return std::string(x) + "/stoke/farm-jobs";
    const char* home = std::getenv("HOME");
    return std::string(home && *home ? home : "/tmp") + "/.local/state/stoke/farm-jobs";
}

void saveJobRecord(const JobRecord& r)
{
    const Json j = toJson(r);
    writeJson(r.farmDir + "/jobs/" + r.jobId + ".json", j);
    writeJson(jobRegistryDir() + "/" + r.jobId + ".json", j);
}

JobRecord loadJobRecord(const std::string& jobId, const std::string& farmDir)
{
    const std::string path = farmDir.empty() ? jobRegistryDir() + "/" + jobId + ".json"
                                             : (fs::path(farmDir) / "farm" / "jobs" / (jobId + ".json")).string();
    std::ifstream in(path);
    if (!in)
        throw UsageError("no stoke farm record of job " + jobId + " (looked for " + path +
                         (farmDir.empty() ? "; pass --dir with the job's output folder, or set STOKE_FARM_JOBS" : "") +
                         ")");
    std::stringstream text;
    text << in.rdbuf();
    Json j;
    try {
        j = Json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
        throw IoError(path + ": not a stoke farm job record: " + e.what());
    }
    return fromJson(j, path);
}

std::string taskLogPath(const JobRecord& r, int task)
{
    return replaceAll(replaceAll(r.logPattern, "%A", r.jobId), "%a", std::to_string(task));
}

std::string taskExitPath(const JobRecord& r, int task)
{
    return r.farmDir + "/state/" + r.jobId + "_" + std::to_string(task) + ".exit";
}

}  // namespace stoke::farm
