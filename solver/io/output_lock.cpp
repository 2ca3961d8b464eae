#include "solver/io/output_lock.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"

namespace stoke {
namespace {

// The holder's record: one fixed-size pwrite at offset 0, so that shared holders writing theirs
// at once never leave a torn line (writes to a regular file do not interleave on Linux).
constexpr size_t kRecordBytes = 256;

struct Held {
    int fd = -1;
    int count = 0;
};

std::mutex& heldMutex()
{
    static std::mutex m;
    return m;
}
std::map<std::string, Held>& heldFolders()
{
    static std::map<std::string, Held> m;
    return m;
}

std::string record(const std::string& command)
{
    char host[256] = "unknown";
    if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown");
    host[sizeof host - 1] = '\0';
    std::string r = command + ", pid " + std::to_string(long(::getpid())) + " on host " + host;
    r.resize(kRecordBytes - 1, ' ');
    return r + "\n";
}

std::string holderOf(int fd)
{
    char buf[kRecordBytes + 1] = {};
    const ssize_t n = ::pread(fd, buf, kRecordBytes, 0);
    std::string r(buf, size_t(n > 0 ? n : 0));
    while (!r.empty() && (r.back() == ' ' || r.back() == '\n')) r.pop_back();
    return r.empty() ? "a run that has not yet said who it is" : r;
}

}  // namespace

std::string OutputLock::lockPath(const std::string& dir) { return dir + "/.stoke.lock"; }

OutputLock::OutputLock(const std::string& dir, const std::string& command, Mode mode)
{
    makeDirectories(dir);
    std::error_code ec;
    mKey = std::filesystem::weakly_canonical(dir, ec).string();
    if (ec || mKey.empty()) mKey = dir;

    std::lock_guard<std::mutex> guard(heldMutex());
    Held& held = heldFolders()[mKey];
    if (held.count > 0) {
        ++held.count;
        return;
    }
    const std::string path = lockPath(dir);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
        heldFolders().erase(mKey);
        throw IoError(path + ": cannot create the folder's lock file (" + std::strerror(errno) + ")");
    }
    if (::flock(fd, (mode == Mode::Shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
        const int err = errno;
        const std::string holder = holderOf(fd);
        ::close(fd);
        heldFolders().erase(mKey);
        if (err == EWOULDBLOCK)
            throw IoError(dir + ": another stoke run is writing this folder (" + holder +
                          "); wait for it to end or choose another output folder");
        throw IoError(path + ": cannot lock the folder (" + std::strerror(err) + ")");
    }
    const std::string r = record(command);
    (void)!::pwrite(fd, r.data(), r.size(), 0);  // only the message of a refused run reads it
    held.fd = fd;
    held.count = 1;
}

OutputLock::~OutputLock()
{
    std::lock_guard<std::mutex> guard(heldMutex());
    auto it = heldFolders().find(mKey);
    if (it == heldFolders().end() || --it->second.count > 0) return;
    ::close(it->second.fd);  // releases the flock
    heldFolders().erase(it);
}

}  // namespace stoke
