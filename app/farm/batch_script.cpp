// The script is plain bash so that a studio can read it (`--dry-run` prints it), run one task by
// hand (SLURM_ARRAY_TASK_ID=3 bash script.sh) and adapt it.
#include "app/farm/batch_script.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace stoke::farm {

std::string shellQuote(const std::string& word)
{
    bool plain = !word.empty();
    for (char c : word)
        plain = plain &&
                (std::isalnum(static_cast<unsigned char>(c)) || std::string("_./=:,+-@%").find(c) != std::string::npos);
    if (plain) return word;
    std::string out = "'";
    for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

namespace {

// sbatch reads a directive's value up to white space unless it is in double quotes.
std::string directiveValue(const std::string& v)
{
    if (v.find_first_of(" \t\"") == std::string::npos) return v;
    std::string out = "\"";
    for (char c : v) out += c == '"' ? std::string("\\\"") : std::string(1, c);
    return out + "\"";
}

std::string wordList(const std::vector<std::string>& words)
{
    std::string out;
    for (const std::string& w : words) out += " " + shellQuote(w);
    return out;
}

}  // namespace

int chunkCount(int firstFrame, int lastFrame, int chunk) { return (lastFrame - firstFrame + chunk) / chunk; }

std::pair<int, int> chunkFrames(int firstFrame, int lastFrame, int chunk, int task)
{
    const int a = firstFrame + (task - 1) * chunk;
    return {a, std::min(a + chunk - 1, lastFrame)};
}

std::string batchScriptText(const ArrayScript& s)
{
    std::ostringstream o;
    o << "#!/bin/bash\n";
    o << "# " << s.title << "\n";
    o << "# Written by `stoke farm` (docs/farm.md). Task SLURM_ARRAY_TASK_ID (1.." << s.taskCount
      << ") does its share; to run one by hand: SLURM_ARRAY_TASK_ID=1 bash THIS_FILE\n";
    if (!s.slurm.jobName.empty()) o << "#SBATCH --job-name=" << directiveValue(s.slurm.jobName) << "\n";
    o << "#SBATCH --array=1-" << s.taskCount << "\n";
    if (!s.slurm.partition.empty()) o << "#SBATCH --partition=" << directiveValue(s.slurm.partition) << "\n";
    if (s.slurm.cpusPerTask > 0) o << "#SBATCH --cpus-per-task=" << s.slurm.cpusPerTask << "\n";
    if (!s.slurm.timeLimit.empty()) o << "#SBATCH --time=" << directiveValue(s.slurm.timeLimit) << "\n";
    o << "#SBATCH --output=" << directiveValue(s.logPattern) << "\n";
    for (const std::string& a : s.slurm.sbatchArgs) o << "#SBATCH " << a << "\n";
    o << "\n";
    o << "set -u\n";
    o << "task=${SLURM_ARRAY_TASK_ID:?stoke farm: this script runs as a Slurm array task (sbatch), or set "
         "SLURM_ARRAY_TASK_ID}\n";
    o << "job=${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-manual}}\n";
    o << "if (( task < 1 || task > " << s.taskCount << " )); then\n";
    o << "  echo \"stoke farm: this job has tasks 1 to " << s.taskCount << ", not $task\" >&2\n";
    o << "  exit 2\n";
    o << "fi\n";
    o << "echo \"stoke farm: job $job task $task on $(hostname) at $(date -Iseconds)\"\n";
    for (const std::string& line : s.slurm.setup) o << line << "\n";
    o << s.body;
    o << "printf 'stoke farm: running'; printf ' %q' \"${cmd[@]}\"; echo\n";
    o << "\"${cmd[@]}\"\n";
    o << "rc=$?\n";
    o << "# The exit status outlives Slurm's memory of the job: stoke farm status reads it.\n";
    o << "state=" << shellQuote(s.stateDir) << "/${job}_${task}.exit\n";
    o << "mkdir -p " << shellQuote(s.stateDir) << " && printf '%d\\n' \"$rc\" > \"$state.tmp.$$\" && mv -f "
         "\"$state.tmp.$$\" \"$state\"\n";
    o << "echo \"stoke farm: task $task finished with exit status $rc at $(date -Iseconds)\"\n";
    o << "exit \"$rc\"\n";
    return o.str();
}

std::string renderTaskBody(const std::string& stoke, const std::string& scene,
                           const std::vector<std::string>& renderArgs, int firstFrame, int lastFrame, int chunk)
{
    std::ostringstream o;
    o << "# Frames " << firstFrame << "-" << lastFrame << ", " << chunk << " per task.\n";
    o << "first=$(( " << firstFrame << " + (task - 1) * " << chunk << " ))\n";
    o << "last=$(( first + " << chunk - 1 << " ))\n";
    o << "(( last > " << lastFrame << " )) && last=" << lastFrame << "\n";
    o << "cmd=(" << shellQuote(stoke) << " render " << shellQuote(scene) << wordList(renderArgs)
      << " --frames \"$first-$last\" --skip-existing --no-flipbook --share-out"
      << " --threads \"${SLURM_CPUS_PER_TASK:-1}\")\n";
    return o.str();
}

std::string wedgeTaskBody(const std::string& stoke, const std::string& verb, const std::vector<std::string>& scenes,
                          const std::string& dirFlag, const std::vector<std::string>& dirs,
                          const std::vector<std::string>& extraArgs, const std::vector<std::string>& resumeNames)
{
    std::ostringstream o;
    o << "# One variant per task.\n";
    o << "scenes=(''" << wordList(scenes) << ")\n";
    o << "dirs=(''" << wordList(dirs) << ")\n";
    o << "cmd=(" << shellQuote(stoke) << " " << verb << " \"${scenes[task]}\" " << dirFlag << " \"${dirs[task]}\""
      << wordList(extraArgs) << " --threads \"${SLURM_CPUS_PER_TASK:-1}\")\n";
    if (!resumeNames.empty()) {
        o << "names=(''" << wordList(resumeNames) << ")\n";
        o << "# A retried task continues after the last frame it finished.\n";
        o << "[[ -f \"${dirs[task]}/checkpoint/${names[task]}.ckpt\" ]] && cmd+=(--resume)\n";
    }
    return o.str();
}

}  // namespace stoke::farm
