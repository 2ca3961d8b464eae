// What the fuzz targets share. Each target defines LLVMFuzzerTestOneInput. It is built two ways:
//   - with clang's libFuzzer (`./stoke.sh fuzz`, docs/reliability.md), which drives it by coverage;
//   - with replay_main.cpp in the normal build, which feeds it the seed corpus and deterministic
//     mutations of it for a few seconds (ctest fuzz_*), so every target keeps building and running.
// A clean refusal is one of stoke's typed errors (solver/core/errors.h), whose message names the
// file; anything else that escapes (std::out_of_range, a crash, a sanitizer report) is a finding.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "solver/core/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace stoke::fuzz {

// The input as a file of its own (the loaders read paths), rewritten for each input.
inline std::string inputFile(const uint8_t* data, size_t size, const std::string& name)
{
    static const std::string dir = [] {
        const std::string d = "/tmp/stoke_fuzz_" + std::to_string(long(::getpid()));
        (void)!::mkdir(d.c_str(), 0700);
        return d;
    }();
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                  std::streamsize(size));
    return path;
}

// Runs `f`, accepting stoke's typed errors as the clean refusals they are.
template <typename F>
void refusalsAreFine(F&& f)
{
    try {
        f();
    } catch (const SceneError&) {
    } catch (const IoError&) {
    } catch (const UsageError&) {
    }
}

}  // namespace stoke::fuzz
