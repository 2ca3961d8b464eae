// Band-limited, tiling noise after Cook and DeRose 2005 ("Wavelet Noise"), and the divergence-free
// field up-res samples (Kim, Thuerey, James and Gross 2008, sec. 4): the curl of a vector potential
// made of three decorrelated lookups of one noise tile, the potential precomputed on a lattice twice
// as fine as the noise's (its band: wavelengths of 4 to 8 lattice samples) and the curl taken of its
// trilinear interpolant: 24 loads a sample instead of the 81 B-spline taps of evaluating the
// noise's own derivatives, and divergence-free exactly.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "solver/core/vec3.h"

namespace stoke {

// One n^3 tile of wavelet noise: a Gaussian field minus its own downsampled-and-upsampled copy,
// which removes the lower octaves (Cook and DeRose, sec. 3). n is even.
std::vector<float> waveletNoiseTile(int n, uint32_t seed);

// The noise at p (tile samples) by quadratic B-spline, and its gradient (per sample).
float waveletNoiseAt(const std::vector<float>& tile, int n, const Vec3& p, Vec3* gradient);

class CurlNoiseTile {
public:
    // A noise tile of n^3 samples (n a power of two) and the potential on a (2n)^3 lattice.
    CurlNoiseTile(int n, uint32_t seed);

    int size() const { return mN; }  // lattice samples along an axis (2n)
    float maxMagnitude() const { return mMax; }  // a bound on |sample()|
    size_t bytes() const { return mPsi.size() * sizeof(float); }

    // The curl at q (lattice samples, any real; the tile repeats) of the trilinear interpolant of
    // the potential: exactly divergence-free, inside each lattice cell and across its faces (a
    // face's normal component takes only the potential's derivatives along the face, which is
    // continuous there), and scaled to unit RMS per component.
    Vec3 sample(float qx, float qy, float qz) const
    {
        const float fx = std::floor(qx), fy = std::floor(qy), fz = std::floor(qz);
        const float tx = qx - fx, ty = qy - fy, tz = qz - fz;
        const int m = mN - 1;  // mN is a power of two: wrapping is a mask
        const int x0 = int(fx) & m, y0 = int(fy) & m, z0 = int(fz) & m;
        const int x1 = x0 + 1, y1 = (y0 + 1) & m, z1 = (z0 + 1) & m;  // x0 + 1 <= mN: the padded column
        auto at = [&](int x, int y, int z) { return &mPsi[node(x, y, z)]; };
        const float* c[8] = {at(x0, y0, z0), at(x1, y0, z0), at(x0, y1, z0), at(x1, y1, z0),
                             at(x0, y0, z1), at(x1, y0, z1), at(x0, y1, z1), at(x1, y1, z1)};
        auto lerp = [](float a, float b, float t) { return a + t * (b - a); };
        // d psi_q / d x_b of the trilinear interpolant: the differences along b, interpolated
        // across the other two axes (corner n = x + 2 y + 4 z). curl_noise_rows.cpp repeats these
        // operations in this order, lane by lane.
        auto dx = [&](int q) {
            return lerp(lerp(c[1][q] - c[0][q], c[3][q] - c[2][q], ty), lerp(c[5][q] - c[4][q], c[7][q] - c[6][q], ty),
                        tz);
        };
        auto dy = [&](int q) {
            return lerp(lerp(c[2][q] - c[0][q], c[3][q] - c[1][q], tx), lerp(c[6][q] - c[4][q], c[7][q] - c[5][q], tx),
                        tz);
        };
        auto dz = [&](int q) {
            return lerp(lerp(c[4][q] - c[0][q], c[5][q] - c[1][q], tx), lerp(c[6][q] - c[2][q], c[7][q] - c[3][q], tx),
                        ty);
        };
        return Vec3((dy(2) - dz(1)) * mScale, (dz(0) - dx(2)) * mScale, (dx(1) - dy(0)) * mScale);
    }

    // The turbulence of a span of cells at once (the up-res sweep's inner loop), vectorised
    // (curl_noise_rows.cpp): out[a][m] = amplitude[m] * (sum over sets s with weight[s] > 0, then
    // octaves o, of weight[s] * gain[o] * sample(tex[s] * frequency[o])[a]), for m < n. The
    // arrays hold n rounded up to 8 cells (the lanes past n are computed and ignored).
    struct Row {
        const float* tex[2][3] = {};  // per set, per axis
        float weight[2] = {};
        int octaves = 1;
        float frequency[2] = {}, gain[2] = {};
        const float* amplitude = nullptr;
        int n = 0;
        float* out[3] = {};
    };
    void sampleRow(const Row& row) const;

private:
    // The potential's node (x, y, z), x in 0..mN (column mN repeats column 0, so that a cell's two
    // x corners are always neighbours in memory), 4 floats a node (xyz and a pad: one 16-byte
    // load a node, two nodes in one 32-byte load).
    size_t node(int x, int y, int z) const { return 4 * ((size_t(z) * mN + size_t(y)) * size_t(mN + 1) + size_t(x)); }

    int mN = 0;
    float mScale = 1.f;  // makes the curl's RMS per component 1
    float mMax = 0.f;
    std::vector<float> mPsi;  // the potential, nodes as node() lays them out
};

}  // namespace stoke
