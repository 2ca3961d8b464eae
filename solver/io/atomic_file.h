// Writing a file so that readers see either the old file or the whole new one: write to
// PATH.tmp.<pid>, flush and fsync, then rename over PATH.
#pragma once

#include <functional>
#include <string>

namespace stoke {

// Calls write(tmpPath) to produce the file, then renames it into place. On any failure (the writer
// throws, the disk is full, the rename fails) the temporary file is removed and IoError is thrown
// naming `path`; an existing file at `path` is left untouched.
// With `keepPreviousAs`, a file already at `path` is renamed there just before the new one takes its
// place (two generations: a reader finds the new file, or the old one under either name).
void writeFileAtomically(const std::string& path, const std::function<void(const std::string&)>& write,
                         const std::string& keepPreviousAs = {});

// Writes `text` as the whole of `path`, atomically, with the system's reason on failure.
void writeTextFileAtomically(const std::string& path, const std::string& text);

// Creates the directory and its parents. Throws IoError.
void makeDirectories(const std::string& dir);

}  // namespace stoke
