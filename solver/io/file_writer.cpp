// A std::streambuf over a POSIX file descriptor: it records errno of the write(2) that failed and
// feeds what it writes to an XXH3 state (xxhash.h, libxxhash), so checksums cost no second pass.
#include "solver/io/file_writer.h"

#include <cerrno>
#include <cstring>
#include <streambuf>
#include <vector>

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include "solver/core/errors.h"

namespace stoke {

class FileWriter::Buffer : public std::streambuf {
public:
    explicit Buffer(int fd) : mFd(fd), mBytes(1 << 20), mHash(XXH3_createState())
    {
        XXH3_64bits_reset(mHash);
        setp(mBytes.data(), mBytes.data() + mBytes.size());
    }
    ~Buffer() override
    {
        XXH3_freeState(mHash);
        if (mFd >= 0) ::close(mFd);
    }

    int error() const { return mError; }
    uint64_t digest() const { return XXH3_64bits_digest(mHash); }

    // Returns 0 or the errno of the failing close(2).
    int closeFd()
    {
        const int fd = mFd;
        mFd = -1;
        return ::close(fd) == 0 ? 0 : errno;
    }

    // Writes the put area out; false (with error() set) when the system refuses.
    bool drain()
    {
        if (mError != 0) return false;
        const char* p = pbase();
        size_t n = size_t(pptr() - pbase());
        XXH3_64bits_update(mHash, p, n);
        while (n > 0) {
            const ssize_t w = ::write(mFd, p, n);
            if (w < 0) {
                if (errno == EINTR) continue;
                mError = errno;
                return false;
            }
            p += w;
            n -= size_t(w);
        }
        setp(mBytes.data(), mBytes.data() + mBytes.size());
        return true;
    }

protected:
    int_type overflow(int_type c) override
    {
        if (!drain()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }

private:
    int mFd;
    int mError = 0;
    std::vector<char> mBytes;
    XXH3_state_t* mHash;
};

FileWriter::FileWriter(const std::string& path, Mode mode) : mPath(path)
{
    const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (mode == Mode::Append ? O_APPEND : O_TRUNC);
    const int fd = ::open(path.c_str(), flags, 0666);
    if (fd < 0) throw IoError(path + ": cannot create (" + std::strerror(errno) + ")");
    mBuffer = std::make_unique<Buffer>(fd);
    mStream = std::make_unique<std::ostream>(mBuffer.get());
}

FileWriter::~FileWriter() = default;

std::ostream& FileWriter::stream() { return *mStream; }

uint64_t FileWriter::digest()
{
    if (!mBuffer->drain() || !*mStream)
        throw IoError(mPath + ": write failed (" +
                      std::strerror(mBuffer->error() != 0 ? mBuffer->error() : EIO) + ")");
    return mBuffer->digest();
}

void FileWriter::close()
{
    (void)digest();  // flushes, and throws with the write's reason
    if (const int err = mBuffer->closeFd()) throw IoError(mPath + ": close failed (" + std::strerror(err) + ")");
}

}  // namespace stoke
