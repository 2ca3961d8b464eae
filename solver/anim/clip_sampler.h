// One glTF animation sampler (glTF 2.0 spec, "Animations" and its appendix on interpolation):
// key times and output values for a translation, rotation or scale channel, sampled at any time
// with STEP, LINEAR (slerp for rotations) or CUBICSPLINE (cubic Hermite with the stored in- and
// out-tangents scaled by the key interval). Before the first key the first value holds, after
// the last the last, as the spec says.
#pragma once

#include <vector>

namespace stoke {

enum class SamplerInterpolation { Step, Linear, CubicSpline };

struct ClipSampler {
    SamplerInterpolation interpolation = SamplerInterpolation::Linear;
    int width = 3;              // 3 (translation, scale) or 4 (rotation as x, y, z, w)
    std::vector<double> times;  // s, strictly increasing, at least one
    // width values per key; CUBICSPLINE stores (in-tangent, value, out-tangent) per key.
    std::vector<double> values;

    // Writes `width` values at timeSeconds; rotations come out unit length.
    void sample(double timeSeconds, double* out) const;
};

}  // namespace stoke
