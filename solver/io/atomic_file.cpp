// Atomic replacement of a file by write-to-temporary, fsync, rename (POSIX rename(2) is atomic
// within one file system), so a reader or a killed run sees either the old file or the whole new
// one, never a torn write.
#include "solver/io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include "solver/core/errors.h"
#include "solver/io/file_writer.h"

namespace stoke {

namespace {

std::string errnoText(int err) { return std::strerror(err); }

// Flushes the temporary to stable storage before the rename makes it visible: without it a power
// loss after the rename can leave a zero-length file under the final name (ext4 delayed
// allocation).
// Returns an empty string on success, else the reason.
std::string syncFile(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return "cannot reopen the temporary file " + path + ": " + errnoText(errno);
    std::string reason;
    if (::fsync(fd) != 0) reason = "fsync failed: " + errnoText(errno);
    if (::close(fd) != 0 && reason.empty()) reason = "close failed: " + errnoText(errno);
    return reason;
}

// Makes the rename itself durable. Best effort: the new file is already complete and in place, and
// some file systems refuse fsync on a directory.
void syncParentDirectory(const std::string& path)
{
    std::string dir = std::filesystem::path(path).parent_path().string();
    if (dir.empty()) dir = ".";
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    (void)::fsync(fd);
    (void)::close(fd);
}

[[noreturn]] void failWrite(const std::string& path, const std::string& tmpPath,
                            const std::string& reason)
{
    ::unlink(tmpPath.c_str());  // may not exist (the writer failed to create it): ignore ENOENT
    throw IoError(path + ": could not write (" + reason + ")");
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::function<void(const std::string&)>& write,
                         const std::string& keepPreviousAs)
{
    // Same folder as the target, so the rename never crosses a file system; the pid keeps two runs
    // writing the same cache from clobbering each other's temporary.
    const std::string tmpPath = path + ".tmp." + std::to_string(long(::getpid()));
    try {
        write(tmpPath);
    } catch (const std::exception& e) {
        failWrite(path, tmpPath, e.what());
    } catch (...) {
        failWrite(path, tmpPath, "unknown exception from the writer");
    }

    const std::string reason = syncFile(tmpPath);
    if (!reason.empty()) failWrite(path, tmpPath, reason);
    if (!keepPreviousAs.empty() && ::access(path.c_str(), F_OK) == 0 &&
        ::rename(path.c_str(), keepPreviousAs.c_str()) != 0) {
        failWrite(path, tmpPath, "rename to " + keepPreviousAs + " failed: " + errnoText(errno));
    }
    if (::rename(tmpPath.c_str(), path.c_str()) != 0) {
        failWrite(path, tmpPath, "rename from " + tmpPath + " failed: " + errnoText(errno));
    }
    syncParentDirectory(path);
}

void writeTextFileAtomically(const std::string& path, const std::string& text)
{
    writeFileAtomically(path, [&](const std::string& tmp) {
        FileWriter file(tmp);
        file.stream() << text;
        file.close();
    });
}

void makeDirectories(const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": could not create the folder (" + ec.message() + ")");
    // create_directories reports success when `dir` already exists as a regular file.
    if (!std::filesystem::is_directory(dir, ec)) {
        throw IoError(dir + ": could not create the folder (a file of that name exists)");
    }
}

}  // namespace stoke
