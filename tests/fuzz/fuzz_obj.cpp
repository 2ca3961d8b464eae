// The OBJ mesh reader (solver/anim/obj_mesh.h) on arbitrary bytes: a mesh whose triangles index
// its positions, or an IoError naming the file.
#include <cstdlib>

#include "solver/anim/obj_mesh.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string path = stoke::fuzz::inputFile(data, size, "mesh.obj");
    stoke::fuzz::refusalsAreFine([&] {
        const stoke::TriangleMesh mesh = stoke::readObjMesh(path);
        for (const auto& t : mesh.triangles)
            for (uint32_t v : t)
                if (v >= mesh.positions.size()) std::abort();  // a finding: an index past the positions
    });
    return 0;
}
