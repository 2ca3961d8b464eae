// `stoke farm render|wedge|status|retry`: stoke on a Slurm cluster. Frames of a cached simulation
// render independently, so `farm render` submits one job array whose tasks each render a chunk
// of frames; `farm wedge` writes one scene per combination of --set values and simulates each in
// its own array task, then (--then-render) renders each once its simulation has finished
// (--dependency=aftercorr). Tasks share nothing but the file system: every frame is written
// atomically and every task logs to DIR/farm/logs/<job>_<task>.log. docs/farm.md has every flag
// and the batch script --dry-run prints.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>

#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cmd_farm.h"
#include "app/commands.h"
#include "app/farm/batch_script.h"
#include "app/farm/farm_status.h"
#include "app/farm/job_record.h"
#include "app/farm/process.h"
#include "app/farm/slurm.h"
#include "app/farm/wedge.h"
#include "app/render_request.h"
#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/scene_loader.h"

namespace stoke {
namespace {
namespace fs = std::filesystem;
using namespace stoke::farm;

// Flags every submitting command shares.
struct SubmitArgs {
    SlurmOptions slurm;
    std::string stoke;  // the stoke the tasks run; default: this binary
    std::string spp, resolution;
    bool dryRun = false, quiet = false;
};

struct FarmRenderArgs {
    std::string scene, cache, out, frames;
    int chunk = 1;
    SubmitArgs submit;
};

struct FarmWedgeArgs {
    std::string scene, out, frames;
    std::vector<std::string> sets;
    bool thenRender = false;
    SubmitArgs submit;
};

struct FarmJobArgs {
    std::string jobId, dir;
    bool wait = false, json = false, dryRun = false, quiet = false;
    double pollSeconds = 5.0, timeoutSeconds = 0.0;
};

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

std::string thisExecutable()
{
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("stoke") : self.string();
}

std::string timestamp(const char* format)
{
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, format, &tm);
    return buf;
}

// DIR/farm/jobs/<kind>-<name>-<time>-<pid>.sh: unique per submission, kept for retries.
std::string newScriptPath(const std::string& farmDir, const std::string& kind, const std::string& name)
{
    return farmDir + "/jobs/" + kind + "-" + name + "-" + timestamp("%Y%m%d-%H%M%S") + "-" +
           std::to_string(::getpid()) + ".sh";
}

void writeScript(const std::string& path, const std::string& text)
{
    makeDirectories(fs::path(path).parent_path().string());
    writeTextFileAtomically(path, text);
    ::chmod(path.c_str(), 0755);
}

void checkSlurmOptions(const SubmitArgs& a)
{
    if (a.slurm.cpusPerTask < 0) throw UsageError("--cpus-per-task: expected a positive count");
    for (const std::string& s : a.slurm.sbatchArgs)
        if (s.rfind("--", 0) != 0 && s.rfind("-", 0) != 0)
            throw UsageError("--sbatch-arg " + s + ": expected an sbatch option such as --mem=16G");
    if (!a.resolution.empty()) {
        const size_t x = a.resolution.find_first_of("xX");
        bool ok = x != std::string::npos && x > 0 && x + 1 < a.resolution.size();
        for (size_t i = 0; ok && i < a.resolution.size(); ++i)
            ok = i == x || std::isdigit((unsigned char)a.resolution[i]);
        if (!ok) throw UsageError("--resolution: expected WxH (e.g. 1280x720), got \"" + a.resolution + "\"");
    }
    if (!a.spp.empty() && (a.spp.find_first_not_of("0123456789") != std::string::npos || std::stoll(a.spp) < 1))
        throw UsageError("--spp: expected a positive whole number, got \"" + a.spp + "\"");
}

std::vector<std::string> renderFlags(const SubmitArgs& a)
{
    std::vector<std::string> out;
    if (!a.spp.empty()) out.insert(out.end(), {"--spp", a.spp});
    if (!a.resolution.empty()) out.insert(out.end(), {"--resolution", a.resolution});
    return out;
}

// Submits the script (already written) and saves its record. Returns the job id.
std::string submitAndRecord(JobRecord record, const std::vector<std::string>& sbatchArgs)
{
    record.jobId = submitBatch(record.scriptPath, sbatchArgs);
    record.submittedAt = timestamp("%Y-%m-%dT%H:%M:%S%z");
    saveJobRecord(record);
    return record.jobId;
}

std::vector<int> allTasks(int n)
{
    std::vector<int> t;
    for (int i = 1; i <= n; ++i) t.push_back(i);
    return t;
}

void announce(const SubmitArgs& a, const JobRecord& r, const std::string& jobId)
{
    if (a.quiet) {
        std::printf("%s\n", jobId.c_str());
        return;
    }
    std::printf("stoke: submitted job %s: %s, %zu array task%s\n", jobId.c_str(), r.title.c_str(), r.tasks.size(),
                r.tasks.size() == 1 ? "" : "s");
    std::printf("  script %s\n  logs   %s/logs/%s_<task>.log\n  check  stoke farm status %s\n", r.scriptPath.c_str(),
                r.farmDir.c_str(), jobId.c_str(), jobId.c_str());
}

int cmdFarmRender(const FarmRenderArgs& a)
{
    checkSlurmOptions(a.submit);
    if (a.chunk < 1) throw UsageError("--chunk: expected at least 1 frame per task");
    const std::string scenePath = absolute(a.scene);
    const Scene scene = loadScene(scenePath);
    sceneRenderSettings(scene);  // a bad render block is refused here, not in every task
    const std::string cache =
        absolute(a.cache.empty() ? (scene.output.dir.empty() ? "out/" + scene.name : scene.output.dir) : a.cache);
    const std::string out = a.out.empty() ? cache : absolute(a.out);
    int first = 0, last = 0;
    if (!a.frames.empty()) {
        std::tie(first, last) = parseFrameRange(a.frames);
    } else {
        first = -1;
        for (int f = scene.time.startFrame; f <= scene.time.endFrame; ++f) {
            if (!fs::exists(cacheFramePath(cache, scene.name, f))) continue;
            if (first < 0) first = f;
            last = f;
        }
        if (first < 0)
            throw IoError("no cache frames of scene '" + scene.name + "' in " + cache + "/cache (frames " +
                          std::to_string(scene.time.startFrame) + "-" + std::to_string(scene.time.endFrame) +
                          "); run `stoke sim` first, pass --cache or --frames");
    }
    const int tasks = chunkCount(first, last, a.chunk);
    JobRecord record;
    record.kind = "render";
    record.farmDir = out + "/farm";
    record.logPattern = record.farmDir + "/logs/%A_%a.log";
    record.tasks = allTasks(tasks);
    for (int t = 1; t <= tasks; ++t) {
        const auto [f0, f1] = chunkFrames(first, last, a.chunk, t);
        record.taskLabels.push_back(f0 == f1 ? "frame " + std::to_string(f0)
                                             : "frames " + std::to_string(f0) + "-" + std::to_string(f1));
    }
    std::ostringstream title;
    title << "render " << scene.name << " frames " << first << "-" << last << ", " << a.chunk << " per task";
    record.title = title.str();

    ArrayScript script;
    script.title = "stoke farm render: " + record.title + " (" + scenePath + ")";
    script.slurm = a.submit.slurm;
    if (script.slurm.jobName.empty()) script.slurm.jobName = "stoke-render-" + scene.name;
    script.taskCount = tasks;
    script.logPattern = record.logPattern;
    script.stateDir = record.farmDir + "/state";
    std::vector<std::string> args = {"--cache", cache, "--out", out};
    for (const std::string& f : renderFlags(a.submit)) args.push_back(f);
    script.body = renderTaskBody(a.submit.stoke.empty() ? thisExecutable() : a.submit.stoke, scenePath, args, first,
                                 last, a.chunk);
    const std::string text = batchScriptText(script);
    if (a.submit.dryRun) {
        std::printf("%s", text.c_str());
        return 0;
    }
    requireSlurmProgram("sbatch");
    record.scriptPath = newScriptPath(record.farmDir, "render", scene.name);
    writeScript(record.scriptPath, text);
    makeDirectories(record.farmDir + "/logs");
    const std::string id = submitAndRecord(record, {});
    announce(a.submit, record, id);
    return 0;
}

nlohmann::ordered_json readSceneJson(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw SceneError(path + ": cannot open the scene file");
    std::stringstream text;
    text << in.rdbuf();
    try {
        return nlohmann::ordered_json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
        throw SceneError(path + ": not JSON: " + e.what());
    }
}

int cmdFarmWedge(const FarmWedgeArgs& a)
{
    checkSlurmOptions(a.submit);
    const std::string scenePath = absolute(a.scene);
    const Scene base = loadScene(scenePath);
    if (a.thenRender) sceneRenderSettings(base);
    if (!a.frames.empty()) parseFrameRange(a.frames);
    std::vector<WedgeAxis> axes;
    for (const std::string& s : a.sets) axes.push_back(parseSetOption(s));
    const std::string out =
        absolute(a.out.empty() ? (base.output.dir.empty() ? "out/" + base.name : base.output.dir) : a.out);
    const std::vector<WedgeVariant> variants = planWedge(readSceneJson(scenePath), scenePath, axes, out + "/wedge");

    const std::string stoke = a.submit.stoke.empty() ? thisExecutable() : a.submit.stoke;
    std::vector<std::string> scenes, dirs, names, labels;
    for (const WedgeVariant& v : variants) {
        scenes.push_back(v.scenePath);
        dirs.push_back(v.outDir);
        names.push_back(v.name);
        std::string l;
        for (const std::string& s : v.labels) l += (l.empty() ? "" : " ") + s;
        labels.push_back(v.name + ": " + l);
    }
    const int n = int(variants.size());
    JobRecord sim;
    sim.kind = "wedge-sim";
    sim.farmDir = out + "/farm";
    sim.logPattern = sim.farmDir + "/logs/%A_%a.log";
    sim.tasks = allTasks(n);
    sim.taskLabels = labels;
    sim.title = "wedge " + base.name + ": simulate " + std::to_string(n) + " variant" + (n == 1 ? "" : "s");
    ArrayScript simScript;
    simScript.title = "stoke farm wedge: " + sim.title + " (" + scenePath + ")";
    simScript.slurm = a.submit.slurm;
    if (simScript.slurm.jobName.empty()) simScript.slurm.jobName = "stoke-wedge-" + base.name;
    simScript.taskCount = n;
    simScript.logPattern = sim.logPattern;
    simScript.stateDir = sim.farmDir + "/state";
    std::vector<std::string> simArgs;
    if (!a.frames.empty()) simArgs = {"--frames", a.frames};
    simScript.body = wedgeTaskBody(stoke, "sim", scenes, "--out", dirs, simArgs, names);
    const std::string simText = batchScriptText(simScript);

    JobRecord render = sim;
    render.kind = "wedge-render";
    render.title = "wedge " + base.name + ": render " + std::to_string(n) + " variant" + (n == 1 ? "" : "s");
    ArrayScript renderScript = simScript;
    renderScript.title = "stoke farm wedge: " + render.title + " (" + scenePath + ")";
    renderScript.slurm.jobName =
        (a.submit.slurm.jobName.empty() ? "stoke-wedge-" + base.name : a.submit.slurm.jobName) + "-render";
    std::vector<std::string> renderArgs = renderFlags(a.submit);
    renderArgs.push_back("--skip-existing");
    renderScript.body = wedgeTaskBody(stoke, "render", scenes, "--cache", dirs, renderArgs);
    const std::string renderText = batchScriptText(renderScript);

    if (a.submit.dryRun) {
        std::printf("# %d variant%s, written to %s/wedge/ on submission:\n", n, n == 1 ? "" : "s", out.c_str());
        for (int i = 0; i < n; ++i) std::printf("#   task %d: %s\n", i + 1, labels[size_t(i)].c_str());
        std::printf("%s", simText.c_str());
        if (a.thenRender) {
            std::printf("\n# then, submitted with --dependency=aftercorr:<the job above>:\n");
            std::printf("%s", renderText.c_str());
        }
        return 0;
    }
    requireSlurmProgram("sbatch");
    writeWedgeScenes(variants);
    makeDirectories(sim.farmDir + "/logs");
    sim.scriptPath = newScriptPath(sim.farmDir, "wedge-sim", base.name);
    writeScript(sim.scriptPath, simText);
    std::string renderId;
    if (a.thenRender) {
        // The render array is submitted after the simulation: it depends on the simulation's id.
        render.scriptPath = newScriptPath(render.farmDir, "wedge-render", base.name);
        writeScript(render.scriptPath, renderText);
    }
    sim.jobId = submitBatch(sim.scriptPath, {});
    sim.submittedAt = timestamp("%Y-%m-%dT%H:%M:%S%z");
    saveJobRecord(sim);  // kept even if the render's submission fails below
    if (a.thenRender) {
        render.dependency = "aftercorr:" + sim.jobId;
        renderId = submitAndRecord(render, {"--dependency=" + render.dependency});
        render.jobId = renderId;
        sim.thenRenderJob = renderId;
        saveJobRecord(sim);
    }
    if (a.submit.quiet) {
        std::printf("%s\n", sim.jobId.c_str());
        if (a.thenRender) std::printf("%s\n", renderId.c_str());
        return 0;
    }
    std::printf("stoke: wrote %d variant%s of %s into %s/wedge/\n", n, n == 1 ? "" : "s", base.name.c_str(),
                out.c_str());
    for (int i = 0; i < n; ++i) std::printf("  task %d: %s\n", i + 1, labels[size_t(i)].c_str());
    announce(a.submit, sim, sim.jobId);
    if (a.thenRender) announce(a.submit, render, renderId);
    return 0;
}

int exitFor(const JobStatus& s)
{
    return s.unresolved() > 0 ? 1 : 0;
}

int cmdFarmStatus(const FarmJobArgs& a)
{
    const JobRecord record = loadJobRecord(a.jobId, a.dir);
    const auto start = std::chrono::steady_clock::now();
    JobStatus s = queryJobStatus(record);
    while (a.wait && !s.finished()) {
        const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (a.timeoutSeconds > 0.0 && waited >= a.timeoutSeconds) {
            std::printf("%s", a.json ? (jobStatusJson(s) + "\n").c_str() : formatJobStatus(s).c_str());
            std::fflush(stdout);
            throw IoError("job " + a.jobId + " is not finished after --timeout " +
                          std::to_string(int(a.timeoutSeconds)) + " s");
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(a.pollSeconds));
        s = queryJobStatus(record);
    }
    std::printf("%s", a.json ? (jobStatusJson(s) + "\n").c_str() : formatJobStatus(s).c_str());
    return exitFor(s);
}

int cmdFarmRetry(const FarmJobArgs& a)
{
    const JobRecord record = loadJobRecord(a.jobId, a.dir);
    const JobStatus s = queryJobStatus(record);
    const std::vector<int> failed = s.failedTasks();
    if (failed.empty()) {
        std::printf("stoke: job %s has no failed tasks left to resubmit (%d pending, %d running, %d done",
                    a.jobId.c_str(), s.count(TaskState::Pending), s.count(TaskState::Running),
                    s.count(TaskState::Done));
        for (const TaskStatus& t : s.tasks)
            if (!t.retriedIn.empty()) std::printf("; task %d resubmitted as job %s", t.task, t.retriedIn.c_str());
        std::printf(")\n");
        return 0;
    }
    const std::string spec = arraySpec(failed);
    std::optional<JobRecord> render;
    if (!record.thenRenderJob.empty()) render = loadJobRecord(record.thenRenderJob, a.dir);
    if (a.dryRun) {
        std::printf("sbatch --parsable --array=%s %s\n", spec.c_str(), record.scriptPath.c_str());
        if (render) {
            std::printf("scancel %s_<task> for tasks %s (blocked on the failed simulations)\n", render->jobId.c_str(),
                        spec.c_str());
            std::printf("sbatch --parsable --array=%s --dependency=aftercorr:<the job above> %s\n", spec.c_str(),
                        render->scriptPath.c_str());
        }
        return 0;
    }
    requireSlurmProgram("sbatch");
    JobRecord again = record;
    again.tasks = failed;
    again.retryOf = record.jobId;
    again.thenRenderJob.clear();
    again.dependency.clear();
    again.jobId = submitBatch(again.scriptPath, {"--array=" + spec});
    again.submittedAt = timestamp("%Y-%m-%dT%H:%M:%S%z");
    std::string renderId;
    if (render) {
        // The old render tasks wait on simulations that failed: they would never run.
        cancelTasks(render->jobId, failed);
        JobRecord r2 = *render;
        r2.tasks = failed;
        r2.retryOf = render->jobId;
        r2.dependency = "aftercorr:" + again.jobId;
        renderId = submitAndRecord(r2, {"--array=" + spec, "--dependency=" + r2.dependency});
        again.thenRenderJob = renderId;
    }
    saveJobRecord(again);
    // The old records say where their failed tasks went, so a second retry of them does nothing.
    JobRecord old = record;
    for (int t : failed) old.retriedIn[t] = again.jobId;
    saveJobRecord(old);
    if (render) {
        JobRecord oldRender = *render;
        for (int t : failed) oldRender.retriedIn[t] = renderId;
        saveJobRecord(oldRender);
    }
    if (a.quiet) {
        std::printf("%s\n", again.jobId.c_str());
        if (!renderId.empty()) std::printf("%s\n", renderId.c_str());
        return 0;
    }
    std::printf("stoke: submitted job %s: task%s %s of job %s again (%s)\n", again.jobId.c_str(),
                failed.size() == 1 ? "" : "s", spec.c_str(), record.jobId.c_str(), record.title.c_str());
    if (!renderId.empty())
        std::printf("stoke: submitted job %s: their renders, after job %s (aftercorr)\n", renderId.c_str(),
                    again.jobId.c_str());
    std::printf("  check  stoke farm status %s\n", again.jobId.c_str());
    return 0;
}

void addSubmitOptions(CLI::App* c, SubmitArgs* a)
{
    c->add_option("--partition", a->slurm.partition, "Slurm partition (default: the cluster's default partition)");
    c->add_option("--cpus-per-task", a->slurm.cpusPerTask,
                  "CPUs per array task; stoke uses as many threads (default 1)")
        ->check(CLI::PositiveNumber);
    c->add_option("--time", a->slurm.timeLimit, "Time limit per task, as sbatch --time takes it (e.g. 2:00:00)");
    c->add_option("--job-name", a->slurm.jobName,
                  "Slurm job name (default: stoke-render-<scene>, stoke-wedge-<scene>)");
    c->add_option("--sbatch-arg", a->slurm.sbatchArgs,
                  "Another #SBATCH directive, e.g. --sbatch-arg=--mem=16G (repeatable)")
        ->allow_extra_args(false);
    c->add_option("--setup", a->slurm.setup,
                  "A shell line each task runs first, e.g. --setup 'module load stoke' (repeatable)")
        ->allow_extra_args(false);
    c->add_option("--stoke", a->stoke,
                  "The stoke binary the tasks run (default: this one; it must be on the shared file system)");
    c->add_option("--spp", a->spp, "Samples per pixel for the renders (default: the render block's)");
    c->add_option("--resolution", a->resolution, "Image size WxH for the renders (default: the render block's)");
    c->add_flag("--dry-run", a->dryRun, "Print the batch script instead of submitting it (nothing is written)");
    c->add_flag("-q,--quiet", a->quiet, "Print only the job id(s)");
}

void addJobOptions(CLI::App* c, FarmJobArgs* a)
{
    c->add_option("job", a->jobId, "The job id stoke farm printed")->required();
    c->add_option("--dir", a->dir, "The job's output folder (default: find the job in the registry, see docs/farm.md)");
}

}  // namespace

Command addFarmCommand(CLI::App& parent)
{
    CLI::App* farm = parent.add_subcommand("farm", "Render frames and run wedges on a Slurm cluster (docs/farm.md)");
    farm->require_subcommand(1);

    auto render = std::make_shared<FarmRenderArgs>();
    CLI::App* r = farm->add_subcommand("render", "Submit a job array whose tasks each render a chunk of cache frames");
    r->add_option("scene", render->scene, "Scene file (JSON)")->required();
    r->add_option("--cache", render->cache,
                  "The folder `stoke sim --out` wrote, on the shared file system (default: the scene's output.dir)");
    r->add_option("--out", render->out, "Output folder for render/, preview/ and farm/ (default: the cache folder)");
    r->add_option("--frames", render->frames, "Frame range A-B (default: the cache frames found in the scene's range)");
    r->add_option("--chunk", render->chunk, "Frames per array task")->capture_default_str()->check(CLI::PositiveNumber);
    addSubmitOptions(r, &render->submit);

    auto wedge = std::make_shared<FarmWedgeArgs>();
    CLI::App* w =
        farm->add_subcommand("wedge", "Simulate one scene per combination of --set values, one array task each");
    w->add_option("scene", wedge->scene, "Scene file (JSON)")->required();
    w->add_option("--set", wedge->sets, "KEY=V1,V2,...: a dotted key of the scene and its values (repeatable)")
        ->required()
        ->allow_extra_args(false);
    w->add_option("--out", wedge->out,
                  "Output folder: variants in DIR/wedge/, logs in DIR/farm/ (default: the scene's output.dir)");
    w->add_option("--frames", wedge->frames, "Frame range A-B to simulate (default: the scene's)");
    w->add_flag("--then-render", wedge->thenRender,
                "Render each variant once its simulation succeeds (a dependent array)");
    addSubmitOptions(w, &wedge->submit);

    auto status = std::make_shared<FarmJobArgs>();
    CLI::App* s =
        farm->add_subcommand("status", "Summarise a job's tasks: pending, running, done, failed (with their logs)");
    addJobOptions(s, status.get());
    s->add_flag("--wait", status->wait, "Wait until no task is pending or running");
    s->add_option("--poll", status->pollSeconds, "Seconds between checks with --wait")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 3600.0));
    s->add_option("--timeout", status->timeoutSeconds, "Give up waiting after this many seconds (default: never)")
        ->check(CLI::NonNegativeNumber);
    s->add_flag("--json", status->json, "Print the status as JSON");

    auto retry = std::make_shared<FarmJobArgs>();
    CLI::App* t =
        farm->add_subcommand("retry", "Resubmit a job's failed tasks only; frames already rendered are skipped");
    addJobOptions(t, retry.get());
    t->add_flag("--dry-run", retry->dryRun, "Print what would be submitted");
    t->add_flag("-q,--quiet", retry->quiet, "Print only the new job id(s)");

    return {farm, [=] {
                if (r->parsed()) return cmdFarmRender(*render);
                if (w->parsed()) return cmdFarmWedge(*wedge);
                if (s->parsed()) return cmdFarmStatus(*status);
                return cmdFarmRetry(*retry);
            }};
}

}  // namespace stoke
