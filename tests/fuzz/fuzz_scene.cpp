// The scene loader (solver/sim/scene_loader.h) on arbitrary JSON text: a Scene or a SceneError.
#include "solver/sim/scene_loader.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    stoke::fuzz::refusalsAreFine([&] { (void)stoke::parseScene(text, "/tmp/stoke_fuzz_scene/scene.json"); });
    return 0;
}
