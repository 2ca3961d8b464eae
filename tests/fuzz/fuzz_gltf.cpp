// The glTF rig loader (solver/anim/gltf_rig.h, over tinygltf) on arbitrary bytes: a rig whose pose
// can be sampled, or an IoError/SceneError naming the file.
#include <cstdlib>
#include <vector>

#include "solver/anim/gltf_rig.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string path = stoke::fuzz::inputFile(data, size, "rig.gltf");
    stoke::fuzz::refusalsAreFine([&] {
        const stoke::Rig rig = stoke::Rig::load(path);
        // A loaded rig must pose without reading past its arrays.
        std::vector<stoke::Vec3d> posed;
        rig.pose(rig.clips().empty() ? -1 : 0, 0.5, &posed);
        for (const auto& t : rig.restMesh().triangles)
            for (uint32_t v : t)
                if (v >= posed.size()) std::abort();  // a finding: an index past the vertices
    });
    return 0;
}
