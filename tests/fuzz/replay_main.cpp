// A main for the fuzz targets in builds without libFuzzer (gcc, the normal suite): feeds the target
// every seed under the given folders, then deterministic mutations of them (bit flips, bytes set to
// boundary values, cuts, repeats, splices of two seeds) until --seconds have passed. A crash or an
// unexpected exception fails the run, as under libFuzzer; the same seed gives the same inputs.
//   fuzz_scene [--seconds S] [--seed N] DIR_OR_FILE...
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_input.h"

namespace {

uint64_t splitMix(uint64_t* s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

std::string readFile(const std::filesystem::path& p)
{
    std::ifstream is(p, std::ios::binary);
    std::ostringstream ss;
    ss << is.rdbuf();
    return ss.str();
}

std::string mutate(const std::vector<std::string>& seeds, uint64_t* rng)
{
    std::string s = seeds[splitMix(rng) % seeds.size()];
    const int edits = 1 + int(splitMix(rng) % 4);
    for (int e = 0; e < edits; ++e) {
        const size_t at = s.empty() ? 0 : size_t(splitMix(rng) % s.size());
        switch (splitMix(rng) % 6) {
        case 0:  // flip a bit
            if (!s.empty()) s[at] = char(s[at] ^ (1 << (splitMix(rng) % 8)));
            break;
        case 1: {  // a boundary value
            static const char values[] = {'\0', '\x7f', '\xff', '-', '9', '"', '{', '[', 'e', '.'};
            if (!s.empty()) s[at] = values[splitMix(rng) % sizeof values];
            break;
        }
        case 2:  // cut the rest
            s.resize(at);
            break;
        case 3: {  // repeat a chunk
            const size_t n = std::min<size_t>(s.size() - at, 1 + splitMix(rng) % 64);
            s.insert(at, s.substr(at, n));
            break;
        }
        case 4: {  // delete a chunk
            const size_t n = std::min<size_t>(s.size() - at, 1 + splitMix(rng) % 64);
            s.erase(at, n);
            break;
        }
        default: {  // splice in a piece of another seed
            const std::string& o = seeds[splitMix(rng) % seeds.size()];
            if (o.empty()) break;
            const size_t from = size_t(splitMix(rng) % o.size());
            s.insert(at, o.substr(from, std::min<size_t>(o.size() - from, 1 + splitMix(rng) % 256)));
            break;
        }
        }
    }
    return s;
}

}  // namespace

int main(int argc, char** argv)
{
    double seconds = 2.0;
    uint64_t rng = 1;
    std::vector<std::string> seeds;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--seconds" && a + 1 < argc) {
            seconds = std::atof(argv[++a]);
        } else if (arg == "--seed" && a + 1 < argc) {
            rng = std::strtoull(argv[++a], nullptr, 10);
        } else if (std::filesystem::is_directory(arg)) {
            for (const auto& e : std::filesystem::directory_iterator(arg))
                if (e.is_regular_file()) seeds.push_back(readFile(e.path()));
        } else if (std::filesystem::is_regular_file(arg)) {
            seeds.push_back(readFile(arg));
        } else {
            std::fprintf(stderr, "%s: no such seed file or folder: %s\n", argv[0], arg.c_str());
            return 2;
        }
    }
    if (seeds.empty()) {
        std::fprintf(stderr, "%s: no seeds given\n", argv[0]);
        return 2;
    }
    for (const std::string& s : seeds) LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    long runs = 0;
    while (std::chrono::steady_clock::now() < end) {
        const std::string s = mutate(seeds, &rng);
        LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
        ++runs;
    }
    std::printf("%s: %zu seeds and %ld mutations, no crash\n", argv[0], seeds.size(), runs);
    return 0;
}
