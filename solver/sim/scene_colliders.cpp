// The scene's "colliders" (docs/scenes.md, "Colliders", "Mesh colliders", "Clips" and "Emit"):
// analytic shapes or mesh files (OBJ, or glTF with a skin and clips), their animation, and what
// they emit.
#include "solver/sim/scene_blocks.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "solver/anim/gltf_rig.h"
#include "solver/anim/mesh_file.h"
#include "solver/anim/obj_mesh.h"
#include "solver/core/errors.h"

namespace stoke {
namespace scene_blocks {
namespace {

// colliders[].shape {"type": "mesh", "file": ...}: the file resolved against the scene's folder
// and loaded once here, so that a missing or broken mesh, or a clip the file lacks, stops the run
// before it starts with the file named.
void readMeshCollider(const JsonReader& r, const JsonObject& o, ColliderSpec* c)
{
    const JsonObject shape(r, o.require("shape"), o.child("shape"), {"type", "file"}, "a shape object");
    const json& fv = shape.require("file");
    const std::string fp = shape.child("file");
    if (!fv.is_string() || fv.get<std::string>().empty()) {
        r.expected(fp, "a mesh file path (.obj, .gltf or .glb)", fv);
    }
    namespace fs = std::filesystem;
    fs::path file(fv.get<std::string>());
    if (file.is_relative()) {
        file = fs::path(r.file()).parent_path() / file;
    }
    c->meshFile = file.lexically_normal().string();
    const MeshFileKind kind = meshFileKind(c->meshFile);
    if (kind == MeshFileKind::Unknown) {
        r.fail(fp, "\"" + fv.get<std::string>() + "\" is not a mesh file this version reads (.obj, .gltf or .glb)");
    }
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        r.fail(fp, "no such mesh file " + c->meshFile);
    }
    try {
        if (kind == MeshFileKind::Obj) {
            readObjMesh(c->meshFile);
            if (o.has("clip")) {
                r.fail(o.child("clip"), c->meshFile + " is an OBJ mesh, which has no skin or clips: a clip needs glTF");
            }
            return;
        }
        const Rig rig = Rig::load(c->meshFile);
        const json* cv = o.find("clip");
        if (!cv) {
            return;
        }
        const std::string cp = o.child("clip");
        const JsonObject clip(r, *cv, cp, {"name", "offset", "speed"}, "a clip object");
        ClipSpec spec;
        spec.name = readName(r, clip.require("name"), clip.child("name"));
        readOptional(clip, "offset", &spec.offsetSeconds, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a time offset in seconds", [](double) { return true; });
        });
        readOptional(clip, "speed", &spec.speed, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a playback rate > 0", [](double x) { return x > 0; });
        });
        if (!rig.skinned()) {
            r.fail(cp, c->meshFile + " has no skin, so clip \"" + spec.name + "\" cannot pose it");
        }
        if (rig.findClip(spec.name) < 0) {
            std::string names;
            for (const RigClip& k : rig.clips()) {
                names += (names.empty() ? "\"" : ", \"") + k.name + "\"";
            }
            r.fail(clip.child("name"), c->meshFile + " has no animation clip named \"" + spec.name + "\" (" +
                                           (names.empty() ? std::string("it has none") : "it has " + names) + ")");
        }
        c->clip = spec;
    } catch (const SceneError& e) {
        if (std::string(e.what()).rfind(r.file() + ":", 0) == 0) {
            throw;  // already one of ours, with the pointer
        }
        r.fail(fp, e.what());
    }
}

// emit.liquid: a liquid scene's collider pours water (scene.h, ColliderLiquidEmit).
ColliderLiquidEmit readLiquidEmit(const JsonReader& r, const json& v, const std::string& ptr, const Scene& scene)
{
    if (!scene.liquid.enabled)
        r.fail(ptr, "a liquid emitter needs a liquid scene (a \"liquid\" block); a gas scene's collider emits "
                    "\"density\", \"fuel\" or \"temperature\"");
    const JsonObject o(r, v, ptr, {"velocity", "rate", "frames"}, "a liquid emit object");
    ColliderLiquidEmit e;
    e.rate = float(r.number(o.require("rate"), o.child("rate"), "a rate > 0 in m^3 per second",
                            [](double x) { return float(x) > 0.f; }));
    if (const json* vv = o.find("velocity")) e.velocity = r.vec3(*vv, o.child("velocity"), "m/s");
    readFrameRange(r, o, scene, &e.startFrame, &e.endFrame);
    return e;
}

ColliderEmit readColliderEmit(const JsonReader& r, const json& v, const std::string& ptr, const Scene& scene)
{
    const JsonObject o(r, v, ptr, {"density", "fuel", "temperature", "frames", "liquid"}, "an emit object");
    ColliderEmit e;
    if (const json* lv = o.find("liquid")) {
        e.liquid = readLiquidEmit(r, *lv, o.child("liquid"), scene);
        for (const char* gasKey : {"density", "fuel", "temperature", "frames"})
            if (o.has(gasKey))
                r.fail(o.child(gasKey), "a liquid scene's collider emits only \"liquid\" (its frames go inside it)");
        return e;
    }
    if (scene.liquid.enabled)
        r.fail(ptr, "a liquid scene's collider emits \"liquid\": {\"rate\": m^3/s, \"velocity\", \"frames\"}");
    if (!o.has("density") && !o.has("fuel") && !o.has("temperature")) {
        r.fail(ptr, "a collider's emit needs at least one of \"density\", \"fuel\", \"temperature\"");
    }
    readOptional(o, "density", &e.density, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (density per second)", [](double d) { return d >= 0; });
    });
    readOptional(o, "fuel", &e.fuel, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (fuel per second)", [](double d) { return d >= 0; });
    });
    if (const json* tv = o.find("temperature")) {
        e.temperature = float(r.number(*tv, o.child("temperature"), "a temperature in kelvin > 0",
                                       [](double x) { return float(x) > 0.f; }));
    }
    readFrameRange(r, o, scene, &e.startFrame, &e.endFrame);
    return e;
}

}  // namespace

void readColliders(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* cv = root.find("colliders");
    if (!cv) {
        return;
    }
    const std::string listPtr = root.child("colliders");
    if (!cv->is_array()) {
        r.expected(listPtr, "an array of collider objects", *cv);
    }
    UniqueNames names(r, listPtr, "collider");
    for (size_t i = 0; i < cv->size(); ++i) {
        const std::string ptr = childPointer(listPtr, i);
        const JsonObject o(r, (*cv)[i], ptr, {"name", "shape", "animation", "clip", "thickness", "emit"},
                           "a collider object");
        ColliderSpec c;
        c.name = names.read(o, i);
        const json& sv = o.require("shape");
        const bool mesh = sv.is_object() && sv.contains("type") && sv["type"] == "mesh";
        if (mesh) {
            readMeshCollider(r, o, &c);
            readOptional(o, "thickness", &c.thickness, [&](const json& v, const std::string& p) {
                return r.number(v, p, "a thickness >= 0 in meters", [](double x) { return x >= 0; });
            });
        } else {
            c.shape = readShape(r, sv, o.child("shape"));
            if (o.has("clip")) {
                r.fail(o.child("clip"), "a clip poses a glTF mesh: give the collider a shape {\"type\": \"mesh\"}");
            }
            if (o.has("thickness")) {
                r.fail(o.child("thickness"), "thickness applies to mesh colliders only");
            }
        }
        if (const json* av = o.find("animation")) {
            c.animation = readAnimation(r, *av, o.child("animation"));
            // The shape is given in the collider's own frame: it must reach the domain at some key.
            const std::vector<TransformKey>& keys = c.animation.keys;
            const bool meets = mesh || std::any_of(keys.begin(), keys.end(), [&](const TransformKey& k) {
                return shapeMeetsBox(posedBounds(c.shape, k), scene->grid.origin, scene->grid.maxCorner());
            });
            if (!meets) {
                r.fail(o.child("animation"), "the posed shape lies entirely outside the domain at every key");
            }
        } else if (!mesh) {
            checkInsideDomain(r, c.shape, *scene, o.child("shape"));
        }
        if (const json* ev = o.find("emit")) {
            c.emit = readColliderEmit(r, *ev, o.child("emit"), *scene);
        }
        scene->colliders.push_back(std::move(c));
    }
}

}  // namespace scene_blocks
}  // namespace stoke
