// Files that end in an XXH3-64 digest of every byte before it (8 bytes, little-endian), so that a
// reader finds damage (a flipped bit, a torn copy) before it trusts the content. Checkpoints use it.
#pragma once

#include <string>

namespace stoke {

class FileWriter;

// Appends the digest of what `w` holds and closes it. Throws IoError like FileWriter::close().
void closeWithDigestTrailer(FileWriter& w);

// Why the file at `path` cannot be trusted, or the empty string when its trailer matches:
// "cannot open (REASON)", "it is too short to hold a checksum", "its checksum does
// not match its content".
std::string digestTrailerProblem(const std::string& path);

}  // namespace stoke
