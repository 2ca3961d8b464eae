// One writer per output folder. A run holds flock(2) on DIR/.stoke.lock for as long as it writes
// there, so a second run started on the same folder is refused at once instead of interleaving
// its frames and checkpoints with the first's; the kernel drops the lock when its process dies,
// so a killed run leaves no stale claim. Farm render tasks, which write disjoint frames of one
// folder by design, share the folder (Mode::Shared): they run beside each other, never beside a
// run that holds it alone.
#pragma once

#include <string>

namespace stoke {

class OutputLock {
public:
    enum class Mode { Exclusive, Shared };

    // Creates `dir` if needed and claims it. `command` ("stoke sim") is recorded for the message a
    // second run gets. Throws IoError "DIR: another stoke run is writing this folder (COMMAND,
    // pid P on host H); wait for it to end or choose another output folder". A folder this process
    // already holds is claimed again at no cost (stoke run simulates, then renders, into one).
    OutputLock(const std::string& dir, const std::string& command, Mode mode = Mode::Exclusive);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

    static std::string lockPath(const std::string& dir);

private:
    std::string mKey;  // the folder's canonical path
};

}  // namespace stoke
