// Wavelet noise (Cook and DeRose 2005): the tile, its B-spline evaluation and the curl lattice.
#include "solver/step/wavelet_noise.h"

#include <algorithm>
#include <stdexcept>

#include "kernels/random.h"
#include "solver/core/parallel.h"

namespace stoke {
namespace {

// The analysis filter of the quadratic B-spline (Cook and DeRose 2005, appendix), taps -16..15
// around 2i, and the refinement filter of the upsampling.
constexpr float kDown[32] = {0.000334f,  -0.001528f, 0.000410f,  0.003545f,  -0.000938f, -0.008233f, 0.002172f,
                             0.019120f,  -0.005040f, -0.044412f, 0.011655f,  0.103311f,  -0.025936f, -0.243780f,
                             0.033979f,  0.655340f,  0.655340f,  0.033979f,  -0.243780f, -0.025936f, 0.103311f,
                             0.011655f,  -0.044412f, -0.005040f, 0.019120f,  0.002172f,  -0.008233f, -0.000938f,
                             0.003546f,  0.000410f,  -0.001528f, 0.000334f};
constexpr float kUp[4] = {0.25f, 0.75f, 0.75f, 0.25f};

int wrap(int i, int n) { return ((i % n) + n) % n; }

// One line of n samples (stride apart) replaced by its downsampled-then-upsampled copy.
void lowPassLine(float* line, int n, size_t stride, std::vector<float>* half)
{
    const int h = n / 2;
    half->assign(size_t(h), 0.f);
    for (int i = 0; i < h; ++i) {
        float s = 0.f;
        for (int k = 2 * i - 16; k < 2 * i + 16; ++k) s += kDown[k - 2 * i + 16] * line[size_t(wrap(k, n)) * stride];
        (*half)[size_t(i)] = s;
    }
    for (int i = 0; i < n; ++i) {
        float s = 0.f;
        for (int k = i / 2; k <= i / 2 + 1; ++k) s += kUp[i - 2 * k + 2] * (*half)[size_t(wrap(k, h))];
        line[size_t(i) * stride] = s;
    }
}

// Quadratic B-spline weights and their derivatives for the three samples around p.
void splineWeights(float p, int* mid, float w[3], float dw[3])
{
    const int m = int(std::ceil(p - 0.5f));
    const float t = float(m) - (p - 0.5f);
    w[0] = 0.5f * t * t;
    w[2] = 0.5f * (1.f - t) * (1.f - t);
    w[1] = 1.f - w[0] - w[2];
    dw[0] = -t;
    dw[2] = 1.f - t;
    dw[1] = 2.f * t - 1.f;
    *mid = m;
}

}  // namespace

std::vector<float> waveletNoiseTile(int n, uint32_t seed)
{
    if (n < 4 || n % 2 != 0) throw std::invalid_argument("waveletNoiseTile: the tile size must be even and >= 4");
    const size_t count = size_t(n) * size_t(n) * size_t(n);
    std::vector<float> noise(count), low(count);
    for (size_t s = 0; s < count; ++s) {
        // Box-Muller from two counter-based uniforms: the same tile on any machine and thread count.
        const float u1 = 1.f - stoke_uniform(uint32_t(s), 0u, seed), u2 = stoke_uniform(uint32_t(s), 1u, seed);
        noise[s] = std::sqrt(-2.f * std::log(u1)) * std::cos(6.28318530718f * u2);
    }
    low = noise;
    const size_t strides[3] = {1, size_t(n), size_t(n) * size_t(n)};
    for (int axis = 0; axis < 3; ++axis) {
        parallelFor(n, [&](int b) {
            std::vector<float> half;
            for (int a = 0; a < n; ++a) {
                // The line along `axis` through (a, b) on the other two axes.
                const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
                float* line = low.data() + size_t(a) * strides[o1] + size_t(b) * strides[o2];
                lowPassLine(line, n, strides[axis], &half);
            }
        });
    }
    for (size_t s = 0; s < count; ++s) noise[s] -= low[s];
    // An odd shift by about half the tile added to itself evens out the variance between even and
    // odd samples that the subtraction leaves (Cook and DeRose, sec. 3.3).
    int offset = n / 2;
    if (offset % 2 == 0) ++offset;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                low[(size_t(z) * n + size_t(y)) * n + size_t(x)] =
                    noise[(size_t((z + offset) % n) * n + size_t((y + offset) % n)) * n + size_t((x + offset) % n)];
    for (size_t s = 0; s < count; ++s) noise[s] += low[s];
    return noise;
}

float waveletNoiseAt(const std::vector<float>& tile, int n, const Vec3& p, Vec3* gradient)
{
    int mid[3];
    float w[3][3], dw[3][3];
    for (int a = 0; a < 3; ++a) splineWeights(p[a], &mid[a], w[a], dw[a]);
    float value = 0.f;
    Vec3 g(0.f, 0.f, 0.f);
    for (int c = 0; c < 3; ++c) {
        const size_t zc = size_t(wrap(mid[2] + c - 1, n));
        for (int b = 0; b < 3; ++b) {
            const size_t yb = size_t(wrap(mid[1] + b - 1, n));
            for (int a = 0; a < 3; ++a) {
                const float s = tile[(zc * size_t(n) + yb) * size_t(n) + size_t(wrap(mid[0] + a - 1, n))];
                value += w[0][a] * w[1][b] * w[2][c] * s;
                g.x += dw[0][a] * w[1][b] * w[2][c] * s;
                g.y += w[0][a] * dw[1][b] * w[2][c] * s;
                g.z += w[0][a] * w[1][b] * dw[2][c] * s;
            }
        }
    }
    if (gradient) *gradient = g;
    return value;
}

CurlNoiseTile::CurlNoiseTile(int n, uint32_t seed) : mN(2 * n)
{
    if (n < 4 || (n & (n - 1)) != 0) throw std::invalid_argument("CurlNoiseTile: the tile size must be a power of two");
    const std::vector<float> tile = waveletNoiseTile(n, seed);
    // The potential's three components read the one tile at offsets well beyond its correlation
    // length (a few samples), so they are independent (Kim et al., sec. 4).
    const Vec3 offsets[3] = {Vec3(0.f, 0.f, 0.f), Vec3(float(n) * 0.37f, float(n) * 0.71f, float(n) * 0.13f),
                             Vec3(float(n) * 0.83f, float(n) * 0.29f, float(n) * 0.59f)};
    mPsi.assign(size_t(mN + 1) * size_t(mN) * size_t(mN) * 4, 0.f);
    parallelFor(mN, [&](int z) {
        for (int y = 0; y < mN; ++y) {
            for (int x = 0; x < mN; ++x) {
                const Vec3 p(0.5f * float(x), 0.5f * float(y), 0.5f * float(z));  // noise samples
                float* out = &mPsi[node(x, y, z)];
                for (int c = 0; c < 3; ++c) out[c] = waveletNoiseAt(tile, n, p + offsets[c], nullptr);
            }
            for (int c = 0; c < 4; ++c) mPsi[node(mN, y, z) + size_t(c)] = mPsi[node(0, y, z) + size_t(c)];
        }
    });
    // RMS and bound of the curl over a fixed set of points spread through the tile (a lattice
    // offset from the samples, so every kind of position within a cell is represented).
    double sumSq = 0.0;
    float most = 0.f;
    size_t count = 0;
    const float step = 0.77f;
    for (float z = 0.13f; z < float(mN); z += step)
        for (float y = 0.29f; y < float(mN); y += step)
            for (float x = 0.41f; x < float(mN); x += step) {
                const Vec3 c = sample(x, y, z);
                sumSq += double(c.x) * c.x + double(c.y) * c.y + double(c.z) * c.z;
                most = std::max(most, length(c));
                ++count;
            }
    mScale = float(1.0 / std::sqrt(sumSq / (3.0 * double(count))));
    // The sampled bound, with room for the positions between the points.
    mMax = 1.5f * most * mScale;
}

}  // namespace stoke
