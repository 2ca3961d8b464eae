// The scene's "output" block (docs/scenes.md, "Output"): the cache folder, the fields written and
// how (half floats, compression), and the meshes written beside them.
#include "solver/sim/scene_blocks.h"

#include <algorithm>
#include <string>
#include <vector>

namespace stoke {
namespace scene_blocks {

void readOutput(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    OutputSettings& out = scene->output;
    out.dir = "out/" + scene->name;
    out.fields = sceneFieldNames(*scene);
    const json* ov = root.find("output");
    if (!ov) {
        return;
    }
    const JsonObject o(r, *ov, root.child("output"),
                       {"dir", "fields", "half", "compression", "collider_meshes", "liquid_mesh", "up_axis"});
    if (const json* dv = o.find("dir")) {
        if (!dv->is_string() || dv->get<std::string>().empty()) {
            r.expected(o.child("dir"), "a non-empty directory path", *dv);
        }
        out.dir = dv->get<std::string>();
    }
    if (const json* fv = o.find("fields")) {
        const std::string p = o.child("fields");
        if (!fv->is_array() || fv->empty()) {
            r.expected(p, "a non-empty array of field names", *fv);
        }
        std::vector<std::string> all = sceneFieldNames(*scene);
        for (const std::string& n : sceneOptionalFieldNames(*scene)) {
            all.push_back(n);
        }
        out.fields.clear();
        for (size_t i = 0; i < fv->size(); ++i) {
            const json& e = (*fv)[i];
            const std::string ep = childPointer(p, i);
            const bool known = e.is_string() &&
                               std::find(all.begin(), all.end(), e.get<std::string>()) != all.end();
            if (!known) {
                std::string list;
                for (const std::string& n : all) {
                    list += (list.empty() ? "\"" : ", \"") + n + "\"";
                }
                r.expected(ep, "one of " + list, e);
            }
            const std::string name = e.get<std::string>();
            if (std::find(out.fields.begin(), out.fields.end(), name) != out.fields.end()) {
                r.fail(ep, "duplicate field \"" + name + "\"");
            }
            out.fields.push_back(name);
        }
    }
    readOptional(o, "liquid_mesh", &out.liquidMesh,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "collider_meshes", &out.colliderMeshes,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "half", &out.half,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "up_axis", &out.zUp,
                 [&](const json& v, const std::string& p) { return r.choice(v, p, {"y", "z"}) == 1; });
    readOptional(o, "compression", &out.compression, [&](const json& v, const std::string& p) {
        const int c = r.choice(v, p, {"blosc", "zip", "none"});
        return c == 0 ? Compression::Blosc : (c == 1 ? Compression::Zip : Compression::None);
    });
}

}  // namespace scene_blocks
}  // namespace stoke
