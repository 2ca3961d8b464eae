// An output file that keeps the operating system's reason when a write fails, and an XXH3-64
// digest of the bytes written through it. iostreams keep no error code (a full disk reads only as
// a failed stream), so every stoke writer that must say "No space left on device" writes here.
#pragma once

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>

namespace stoke {

class FileWriter {
public:
    enum class Mode { Truncate, Append };
    // Creates `path`, truncating it or appending to it. Throws IoError "PATH: cannot create (REASON)".
    explicit FileWriter(const std::string& path, Mode mode = Mode::Truncate);
    ~FileWriter();
    FileWriter(const FileWriter&) = delete;
    FileWriter& operator=(const FileWriter&) = delete;

    std::ostream& stream();
    // The XXH3-64 digest of every byte written so far (flushes first). Throws like close().
    uint64_t digest();
    // Flushes and closes. Throws IoError "PATH: write failed (REASON)" or "PATH: close failed
    // (REASON)", REASON being strerror of the failing call (e.g. "No space left on device").
    void close();

private:
    class Buffer;
    std::string mPath;
    std::unique_ptr<Buffer> mBuffer;
    std::unique_ptr<std::ostream> mStream;
};

}  // namespace stoke
