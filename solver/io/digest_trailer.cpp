#include "solver/io/digest_trailer.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include <xxhash.h>

#include "solver/io/file_writer.h"

namespace stoke {

void closeWithDigestTrailer(FileWriter& w)
{
    const uint64_t digest = w.digest();
    w.stream().write(reinterpret_cast<const char*>(&digest), sizeof digest);
    w.close();
}

std::string digestTrailerProblem(const std::string& path)
{
    errno = 0;
    std::ifstream is(path, std::ios::binary | std::ios::ate);
    if (!is) return "cannot open (" + std::string(errno != 0 ? std::strerror(errno) : "unknown error") + ")";
    const std::streamoff size = is.tellg();
    if (size < std::streamoff(sizeof(uint64_t))) return "it is too short to hold a checksum";
    is.seekg(0);
    XXH3_state_t* state = XXH3_createState();
    XXH3_64bits_reset(state);
    std::vector<char> chunk(1 << 20);
    std::streamoff left = size - std::streamoff(sizeof(uint64_t));
    while (left > 0 && is) {
        const std::streamsize n = std::streamsize(std::min<std::streamoff>(left, std::streamoff(chunk.size())));
        is.read(chunk.data(), n);
        XXH3_64bits_update(state, chunk.data(), size_t(is.gcount()));
        left -= is.gcount();
    }
    const uint64_t computed = XXH3_64bits_digest(state);
    XXH3_freeState(state);
    uint64_t stored = 0;
    is.read(reinterpret_cast<char*>(&stored), sizeof stored);
    if (!is || left != 0) return "it could not be read to its end";
    if (stored != computed) return "its checksum does not match its content";
    return {};
}

}  // namespace stoke
