// The render's cache reader (render/volume_grid.h, over OpenVDB) on arbitrary bytes: the density,
// temperature and flame roles read, or an IoError naming the file and the grid.
#include "render/volume_grid.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string path = stoke::fuzz::inputFile(data, size, "frame.vdb");
    stoke::fuzz::refusalsAreFine([&] {
        stoke::VolumeGrid::Request request;
        request.temperature = true;
        request.flame = true;
        const stoke::VolumeGrid grid(path, request);
        (void)grid.empty();
    });
    return 0;
}
