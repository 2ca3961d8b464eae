// Dotted keys are resolved by hand rather than as RFC 6901 pointers so that the messages can say
// which part of the key the scene lacks and what it has there instead.
#include "app/farm/wedge.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/sim/scene_loader.h"

namespace stoke::farm {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::vector<std::string> split(const std::string& text, char sep)
{
    std::vector<std::string> parts;
    size_t start = 0;
    while (true) {
        const size_t end = text.find(sep, start);
        parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) return parts;
        start = end + 1;
    }
}

std::string typeName(const Json& v)
{
    if (v.is_object()) return "an object";
    if (v.is_array()) return "an array";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number_integer()) return "an integer";
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    return "null";
}

std::string keysOf(const Json& v)
{
    if (v.is_array()) return "an array of " + std::to_string(v.size()) + " (indices 0 to " +
                             std::to_string(v.size() == 0 ? 0 : v.size() - 1) + ")";
    std::string out;
    for (auto it = v.begin(); it != v.end(); ++it) out += (out.empty() ? "" : ", ") + it.key();
    return "the keys " + out;
}

// The value the key names in `scene`. Throws UsageError naming the key.
Json* resolve(Json* scene, const std::string& key, const std::string& sceneFile)
{
    Json* at = scene;
    std::string walked;
    for (const std::string& part : split(key, '.')) {
        const std::string here = walked.empty() ? "the scene" : walked;
        if (part.empty()) throw UsageError("--set " + key + ": empty part in the key");
        if (at->is_object()) {
            auto it = at->find(part);
            if (it == at->end())
                throw UsageError("--set " + key + ": unknown key: " + sceneFile + " has no \"" + part + "\" in " +
                                 here + " (it has " + keysOf(*at) + "); the key must be written in the scene");
            at = &*it;
        } else if (at->is_array()) {
            char* end = nullptr;
            const long index = std::strtol(part.c_str(), &end, 10);
            if (*end != '\0' || index < 0 || size_t(index) >= at->size())
                throw UsageError("--set " + key + ": unknown key: " + here + " in " + sceneFile + " is " + keysOf(*at) +
                                 ", not \"" + part + "\"");
            at = &(*at)[size_t(index)];
        } else {
            throw UsageError("--set " + key + ": unknown key: " + here + " in " + sceneFile + " is " + typeName(*at) +
                             ", it has no \"" + part + "\"");
        }
        walked += (walked.empty() ? "" : ".") + part;
    }
    return at;
}

// `text` as a value of the type `current` has. Throws UsageError naming the key.
Json typedValue(const Json& current, const std::string& key, const std::string& text)
{
    auto wrong = [&](const std::string& expected) {
        return UsageError("--set " + key + "=" + text + ": wrong type: expected " + expected + " (the scene has " +
                          current.dump() + "), got \"" + text + "\"");
    };
    if (current.is_boolean()) {
        if (text == "true") return true;
        if (text == "false") return false;
        throw wrong("true or false");
    }
    if (current.is_number_integer()) {
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0') throw wrong("an integer");
        return v;
    }
    if (current.is_number()) {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v)) throw wrong("a number");
        return v;
    }
    if (current.is_string()) return text;
    throw UsageError("--set " + key + ": the scene's value is " + typeName(current) +
                     "; --set takes keys that hold a number, a boolean or a string");
}

// A value as it appears in a file name: letters, digits and . + - kept, anything else '_'.
std::string nameSafe(const std::string& text)
{
    std::string out;
    for (char c : text)
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-') ? c : '_';
    return out;
}

// Mesh files are resolved against the scene's folder; the variant lives elsewhere, so they are
// made absolute.
void absolutiseMeshFiles(Json* scene, const fs::path& sceneDir)
{
    auto it = scene->find("colliders");
    if (it == scene->end() || !it->is_array()) return;
    for (Json& c : *it) {
        if (!c.is_object() || !c.contains("shape") || !c["shape"].is_object()) continue;
        Json& shape = c["shape"];
        if (!shape.contains("file") || !shape["file"].is_string()) continue;
        const fs::path file = shape["file"].get<std::string>();
        if (file.is_relative()) shape["file"] = fs::absolute(sceneDir / file).lexically_normal().string();
    }
}

}  // namespace

WedgeAxis parseSetOption(const std::string& text)
{
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
        throw UsageError("--set " + text + ": expected KEY=V1[,V2...] (e.g. gas.vorticity=0.1,0.3)");
    WedgeAxis axis;
    axis.key = text.substr(0, eq);
    axis.values = split(text.substr(eq + 1), ',');
    std::set<std::string> seen;
    for (const std::string& v : axis.values) {
        if (v.empty()) throw UsageError("--set " + text + ": empty value in the list");
        if (!seen.insert(v).second) throw UsageError("--set " + text + ": the value " + v + " is listed twice");
    }
    return axis;
}

std::vector<WedgeVariant> planWedge(const Json& scene, const std::string& scenePath, const std::vector<WedgeAxis>& axes,
                                    const std::string& wedgeDir)
{
    if (axes.empty()) throw UsageError("stoke farm wedge: give at least one --set KEY=V1,V2");
    if (!scene.is_object() || !scene.contains("name") || !scene["name"].is_string())
        throw UsageError(scenePath + ": a wedge needs the scene's \"name\" (the variants are named after it)");
    std::set<std::string> keys;
    // The typed values per axis, all checked before any combination is made.
    std::vector<std::vector<Json>> typed(axes.size());
    for (size_t a = 0; a < axes.size(); ++a) {
        if (!keys.insert(axes[a].key).second) throw UsageError("--set " + axes[a].key + ": the key is set twice");
        if (axes[a].key == "name" || axes[a].key.rfind("output.", 0) == 0 || axes[a].key == "output")
            throw UsageError("--set " + axes[a].key + ": the wedge sets the name and output of each variant itself");
        Json copy = scene;
        const Json* current = resolve(&copy, axes[a].key, scenePath);
        for (const std::string& v : axes[a].values) typed[a].push_back(typedValue(*current, axes[a].key, v));
    }
    const std::string base = scene["name"].get<std::string>();
    const fs::path sceneDir = fs::absolute(fs::path(scenePath)).parent_path();
    std::vector<WedgeVariant> out;
    std::vector<size_t> pick(axes.size(), 0);
    std::set<std::string> names;
    while (true) {
        WedgeVariant v;
        v.scene = scene;
        v.name = base;
        for (size_t a = 0; a < axes.size(); ++a) {
            *resolve(&v.scene, axes[a].key, scenePath) = typed[a][pick[a]];
            v.name += "_" + nameSafe(axes[a].key) + "-" + nameSafe(axes[a].values[pick[a]]);
            v.labels.push_back(axes[a].key + "=" + axes[a].values[pick[a]]);
        }
        if (!names.insert(v.name).second)
            throw UsageError("--set: two variants would both be named " + v.name +
                             "; use values that differ in letters or digits");
        v.scenePath = (fs::path(wedgeDir) / (v.name + ".json")).string();
        v.outDir = (fs::path(wedgeDir) / v.name).string();
        v.scene["name"] = v.name;
        if (!v.scene.contains("output") || !v.scene["output"].is_object()) v.scene["output"] = Json::object();
        v.scene["output"]["dir"] = v.outDir;
        absolutiseMeshFiles(&v.scene, sceneDir);
        parseScene(v.scene.dump(2), v.scenePath);  // the loader's own checks (ranges, enums)
        out.push_back(std::move(v));
        // The next combination, last axis fastest.
        size_t a = axes.size();
        while (a > 0) {
            --a;
            if (++pick[a] < axes[a].values.size()) break;
            pick[a] = 0;
            if (a == 0) return out;
        }
    }
}

void writeWedgeScenes(const std::vector<WedgeVariant>& variants)
{
    for (const WedgeVariant& v : variants) {
        makeDirectories(fs::path(v.scenePath).parent_path().string());
        writeTextFileAtomically(v.scenePath, v.scene.dump(2) + "\n");
    }
}

}  // namespace stoke::farm
