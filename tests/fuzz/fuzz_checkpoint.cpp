// The checkpoint reader (solver/sim/checkpoint.h) on arbitrary content. The input is the file
// without its checksum trailer: the target appends a matching one, so the fuzzer reaches the parser
// behind the checksum (a damaged file never gets there; test_simulation covers that refusal).
// The solver is a small fire with embers, as the seed (corpus/checkpoint/) was written from.
#include <memory>

#include <xxhash.h>

#include "solver/sim/checkpoint.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/smoke_solver.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

// The scene of the seed corpus; tests/fuzz/README.md says how the seed was made from it.
const char* kScene = R"({
  "domain": {"min": [0, 0, 0], "max": [0.5, 0.5, 0.5], "voxel_size": 0.0625},
  "time": {"fps": 24, "start_frame": 1, "end_frame": 2},
  "fire": {"embers": {"rate": 2000}},
  "sources": [{"shape": {"type": "sphere", "center": [0.25, 0.1, 0.25], "radius": 0.1},
               "fuel": 1, "temperature": 1200}]
})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static const stoke::Scene scene = stoke::parseScene(kScene, "/tmp/stoke_fuzz_checkpoint/fire.json");
    std::string bytes(reinterpret_cast<const char*>(data), size);
    const uint64_t digest = XXH3_64bits(bytes.data(), bytes.size());
    bytes.append(reinterpret_cast<const char*>(&digest), sizeof digest);
    const std::string path =
        stoke::fuzz::inputFile(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "fire.ckpt");
    stoke::fuzz::refusalsAreFine([&] {
        stoke::SmokeSolver solver(scene);
        stoke::readCheckpoint(path, &solver);
    });
    return 0;
}
