// Byte-level views of a VDB file, for the tests that damage one on purpose.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace stoke::test {

// Where a VDB file's blosc blocks holding more than blosc's 16-byte header start: each is a 64-bit
// compressed size, then blosc's header (format version 2 first, that size again at its byte 12).
inline std::vector<size_t> bloscBlockOffsets(const std::string& bytes)
{
    std::vector<size_t> out;
    for (size_t p = 0; p + 24 < bytes.size(); ++p) {
        int64_t n = 0;
        uint32_t again = 0;
        std::memcpy(&n, bytes.data() + p, 8);
        std::memcpy(&again, bytes.data() + p + 20, 4);
        if (n > 16 && n < int64_t(bytes.size()) && bytes[p + 8] == 2 && int64_t(again) == n) out.push_back(p);
    }
    return out;
}

}  // namespace stoke::test
