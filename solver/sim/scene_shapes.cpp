// The shapes of scene files (docs/scenes.md, "Shapes"): a sphere, box or capsule read from its
// object, and the checks that place one against the domain.
#include "solver/sim/scene_blocks.h"

#include <string>

namespace stoke {
namespace scene_blocks {

void checkBoxOrder(const JsonReader& r, const JsonObject& o, const Vec3& lo, const Vec3& hi)
{
    for (int a = 0; a < 3; ++a) {
        if (!(hi[a] > lo[a])) {
            const json& maxV = o.require("max");
            r.expected(childPointer(o.child("max"), size_t(a)),
                       "a number of meters greater than min[" + std::to_string(a) + "] (" +
                           dumpShort(o.require("min")[size_t(a)]) + ")",
                       maxV[size_t(a)]);
        }
    }
}

Shape readShape(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, "a shape object");
    Shape s;
    const int type = r.choice(o.require("type"), o.child("type"), {"sphere", "box", "capsule"});
    s.type = type == 0 ? ShapeType::Sphere : (type == 1 ? ShapeType::Box : ShapeType::Capsule);
    if (s.type == ShapeType::Capsule) {
        o.allowOnly({"type", "a", "b", "radius"});
        s.a = r.vec3(o.require("a"), o.child("a"), "m");
        s.b = r.vec3(o.require("b"), o.child("b"), "m");
        s.radius = float(r.number(o.require("radius"), o.child("radius"),
                                  "a positive number of meters", [](double x) { return x > 0; }));
    } else if (s.type == ShapeType::Sphere) {
        o.allowOnly({"type", "center", "radius"});
        s.center = r.vec3(o.require("center"), o.child("center"), "m");
        s.radius = float(r.number(o.require("radius"), o.child("radius"),
                                  "a positive number of meters", [](double x) { return x > 0; }));
    } else {
        o.allowOnly({"type", "min", "max"});
        s.min = r.vec3(o.require("min"), o.child("min"), "m");
        s.max = r.vec3(o.require("max"), o.child("max"), "m");
        checkBoxOrder(r, o, s.min, s.max);
    }
    return s;
}

bool shapeMeetsBox(const Shape& s, const Vec3& lo, const Vec3& hi)
{
    if (s.type == ShapeType::Capsule) {
        // The capsule's bounding box is conservative: close enough for a placement check.
        Vec3 blo, bhi;
        s.bounds(&blo, &bhi);
        for (int a = 0; a < 3; ++a)
            if (bhi[a] < lo[a] || blo[a] > hi[a]) return false;
        return true;
    }
    if (s.type == ShapeType::Box) {
        for (int a = 0; a < 3; ++a) {
            if (s.max[a] < lo[a] || s.min[a] > hi[a]) {
                return false;
            }
        }
        return true;
    }
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double c = s.center[a];
        const double e = c < lo[a] ? lo[a] - c : (c > hi[a] ? c - hi[a] : 0.0);
        d2 += e * e;
    }
    return d2 <= double(s.radius) * double(s.radius);
}

void checkInsideDomain(const JsonReader& r, const Shape& s, const Scene& scene, const std::string& ptr)
{
    if (!shapeMeetsBox(s, scene.grid.origin, scene.grid.maxCorner())) {
        r.fail(ptr, "the shape lies entirely outside the domain");
    }
}

}  // namespace scene_blocks
}  // namespace stoke
