// The film (see film.h): channel packing for the EXR and the sRGB preview.
#include "render/film.h"

#include <algorithm>
#include <cmath>

namespace stoke {

std::vector<float> Film::exrChannels(float s) const
{
    const size_t count = size_t(exrChannelCount());
    std::vector<float> out(mPixels.size() * count);
    for (size_t n = 0; n < mPixels.size(); ++n) {
        const PixelValue& p = mPixels[n];
        const Vec3 b = p.beauty() * s, e = p.emission * s, c = p.scatter * s, q = p.points * s;
        const float v[kExrChannels + 3] = {b.x, b.y, b.z, p.alpha, p.depth, e.x, e.y,
                                           e.z, c.x, c.y, c.z,     q.x,     q.y, q.z};
        std::copy(v, v + count, out.begin() + std::ptrdiff_t(n * count));
    }
    return out;
}

float srgbEncode(float linear)
{
    const float x = std::min(1.f, std::max(0.f, linear));
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.f / 2.4f) - 0.055f;
}

std::vector<unsigned char> Film::previewSrgb(float s) const
{
    std::vector<unsigned char> out(mPixels.size() * 3);
    for (size_t n = 0; n < mPixels.size(); ++n) {
        const PixelValue& p = mPixels[n];
        // Premultiplied over: the background shows through the volume's transmittance.
        const Vec3 c = (p.beauty() + p.background * (1.f - p.alpha)) * s;
        for (int a = 0; a < 3; ++a) out[3 * n + size_t(a)] = (unsigned char)std::lround(255.f * srgbEncode(c[a]));
    }
    return out;
}

}  // namespace stoke
