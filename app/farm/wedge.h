// Wedges: one scene per combination of `--set KEY=V1,V2,...` values. A key is a dotted path into
// the scene's JSON ("gas.vorticity", "sources.0.density": object keys by name, array elements by
// index); it must be written in the scene, and every value must have the type the scene gives it
// (a number for a number, an integer for an integer, true/false for a boolean, any text for a
// string). Everything is checked before a file is written or a job submitted, and each variant is
// validated by the scene loader itself.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace stoke::farm {

// One --set: the key and its values as typed.
struct WedgeAxis {
    std::string key;
    std::vector<std::string> values;
};

// "gas.vorticity=0.1,0.3". Throws UsageError naming the option.
WedgeAxis parseSetOption(const std::string& text);

struct WedgeVariant {
    std::string name;                 // <scene>_<key>-<value>[_<key>-<value>...]
    std::vector<std::string> labels;  // "gas.vorticity=0.3", one per axis
    nlohmann::ordered_json scene;     // the scene with the values set, its name and output.dir
    std::string scenePath, outDir;    // DIR/wedge/<name>.json, DIR/wedge/<name>
};

// Every combination (the first axis varies slowest), checked against the scene at `scenePath`
// (its JSON `scene`). Throws UsageError naming the key for an unknown key or a wrong type, and
// SceneError when the loader refuses a variant.
std::vector<WedgeVariant> planWedge(const nlohmann::ordered_json& scene, const std::string& scenePath,
                                    const std::vector<WedgeAxis>& axes, const std::string& wedgeDir);

// Writes each variant's scene file atomically (creating wedgeDir).
void writeWedgeScenes(const std::vector<WedgeVariant>& variants);

}  // namespace stoke::farm
