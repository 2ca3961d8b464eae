// A collider's "animation" (docs/scenes.md, "Animation"): transform keys with a translation, a
// rotation (a quaternion or an axis and angle) and a scale, and the box a shape sweeps at a key.
#include "solver/sim/scene_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stoke {
namespace scene_blocks {
namespace {

// A key's rotation: a quaternion [w, x, y, z] (normalised here) or {"axis": [x, y, z], "angle_deg": a}.
void readKeyRotation(const JsonReader& r, const json& v, const std::string& ptr, TransformKey* key)
{
    double q[4] = {1.0, 0.0, 0.0, 0.0};
    if (v.is_object()) {
        const JsonObject o(r, v, ptr, {"axis", "angle_deg"});
        const Vec3 axis = r.vec3(o.require("axis"), o.child("axis"), "a direction");
        const double n = std::sqrt(double(dot(axis, axis)));
        if (!(n > 0.0)) {
            r.expected(o.child("axis"), "a non-zero direction", o.require("axis"));
        }
        const double angle = r.number(o.require("angle_deg"), o.child("angle_deg"), "an angle in degrees",
                                      [](double) { return true; }) * M_PI / 180.0;
        q[0] = std::cos(angle / 2);
        for (int a = 0; a < 3; ++a) {
            q[a + 1] = std::sin(angle / 2) * double(axis[a]) / n;
        }
    } else {
        const char* phrase = "a non-zero quaternion [w, x, y, z] or an {\"axis\", \"angle_deg\"} object";
        if (!v.is_array() || v.size() != 4) {
            r.expected(ptr, phrase, v);
        }
        double n2 = 0.0;
        for (size_t a = 0; a < 4; ++a) {
            if (!v[a].is_number() || !std::isfinite(v[a].get<double>())) {
                r.expected(ptr, phrase, v);
            }
            q[a] = v[a].get<double>();
            n2 += q[a] * q[a];
        }
        if (!(n2 > 1e-12)) {
            r.expected(ptr, phrase, v);
        }
        for (double& c : q) {
            c /= std::sqrt(n2);
        }
    }
    std::copy(q, q + 4, key->rotate);
}

}  // namespace

ColliderAnimation readAnimation(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, {"interpolation", "keys"}, "an animation object");
    ColliderAnimation anim;
    readOptional(o, "interpolation", &anim.interpolation, [&](const json& x, const std::string& p) {
        const int c = r.choice(x, p, {"linear", "step", "smooth"});
        return c == 0 ? Interpolation::Linear : (c == 1 ? Interpolation::Step : Interpolation::Smooth);
    });
    const json& kv = o.require("keys");
    const std::string keysPtr = o.child("keys");
    if (!kv.is_array() || kv.empty()) {
        r.expected(keysPtr, "a non-empty array of key objects", kv);
    }
    for (size_t i = 0; i < kv.size(); ++i) {
        const JsonObject k(r, kv[i], childPointer(keysPtr, i), {"time", "translate", "rotate", "scale"},
                           "a key object");
        TransformKey key;
        if (i == 0) {
            key.timeSeconds = r.number(k.require("time"), k.child("time"), "a time in seconds",
                                       [](double) { return true; });
        } else {
            const double prev = anim.keys.back().timeSeconds;
            key.timeSeconds = r.number(k.require("time"), k.child("time"),
                                       "a time in seconds greater than the previous key's (" +
                                           formatNumber(prev) + ")",
                                       [&](double x) { return x > prev; });
        }
        readOptional(k, "translate", &key.translate,
                     [&](const json& x, const std::string& p) { return r.vec3(x, p, "m"); });
        if (const json* rv = k.find("rotate")) {
            readKeyRotation(r, *rv, k.child("rotate"), &key);
        }
        if (const json* sv = k.find("scale")) {
            const std::string p = k.child("scale");
            key.scale = r.vec3(*sv, p, "scale factors");
            if (!(key.scale.x > 0.f && key.scale.y > 0.f && key.scale.z > 0.f)) {
                r.expected(p, "an array of 3 scale factors > 0", *sv);
            }
        }
        anim.keys.push_back(key);
    }
    return anim;
}

Shape posedBounds(const Shape& s, const TransformKey& key)
{
    Vec3 lo, hi;
    s.bounds(&lo, &hi);
    const double w = key.rotate[0], x = key.rotate[1], y = key.rotate[2], z = key.rotate[3];
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    Shape out;
    out.type = ShapeType::Box;
    out.min = Vec3(std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max());
    out.max = -out.min;
    for (int c = 0; c < 8; ++c) {
        const double p[3] = {double(c & 1 ? hi.x : lo.x) * key.scale.x, double(c & 2 ? hi.y : lo.y) * key.scale.y,
                             double(c & 4 ? hi.z : lo.z) * key.scale.z};
        for (int a = 0; a < 3; ++a) {
            const float q = float(m[a][0] * p[0] + m[a][1] * p[1] + m[a][2] * p[2] + key.translate[a]);
            out.min[a] = std::min(out.min[a], q);
            out.max[a] = std::max(out.max[a], q);
        }
    }
    return out;
}

}  // namespace scene_blocks
}  // namespace stoke
