// The liquid's particles, structure of arrays: position (m, world), velocity (m/s) and a stable id
// (Houdini's and Blender's `id`), in a deterministic order (seeding order, then emission order).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace stoke {

struct LiquidParticles {
    std::vector<float> px, py, pz;
    std::vector<float> vx, vy, vz;
    std::vector<uint32_t> id;
    // APIC's affine velocity (Jiang et al. 2015): c[3 a + b] = d(v_a)/d(x_b), 1/s; zero for FLIP.
    std::vector<float> c[9];

    size_t size() const { return px.size(); }
    bool empty() const { return px.empty(); }
    void push(float x, float y, float z, float u, float v, float w, uint32_t ident)
    {
        px.push_back(x);
        py.push_back(y);
        pz.push_back(z);
        vx.push_back(u);
        vy.push_back(v);
        vz.push_back(w);
        id.push_back(ident);
        for (auto& a : c) a.push_back(0.f);
    }
    // Every per-particle array, for moving particles as a whole (compaction, checkpoints).
    std::vector<std::vector<float>*> floatArrays()
    {
        std::vector<std::vector<float>*> out = {&px, &py, &pz, &vx, &vy, &vz};
        for (auto& a : c) out.push_back(&a);
        return out;
    }
    std::vector<const std::vector<float>*> floatArrays() const
    {
        std::vector<const std::vector<float>*> out = {&px, &py, &pz, &vx, &vy, &vz};
        for (const auto& a : c) out.push_back(&a);
        return out;
    }
};

}  // namespace stoke
