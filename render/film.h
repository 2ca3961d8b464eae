// The film of one frame: per pixel, the premultiplied radiance and its emission and scattering
// parts (linear Rec.709), alpha (1 - transmittance of the volume), the depth of the first
// significant density (m along the camera's view axis, +inf where there is none) and the
// background the camera sees there (the environment), for the preview. Samples are box-filtered
// within the pixel; depth keeps the nearest sample.
#pragma once

#include <limits>
#include <vector>

#include "solver/core/vec3.h"

namespace stoke {

struct PixelValue {
    Vec3 emission, scatter;     // premultiplied radiance parts
    Vec3 points;                // the points' (embers', foam's) part: their emission and scattered light
    float alpha = 0.f;
    float depth = std::numeric_limits<float>::infinity();
    Vec3 background;            // environment radiance behind the pixel
    Vec3 beauty() const { return emission + scatter + points; }
};

class Film {
public:
    Film(int width, int height) : mWidth(width), mHeight(height), mPixels(size_t(width) * size_t(height)) {}
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    PixelValue& at(int x, int y) { return mPixels[size_t(x) + size_t(mWidth) * size_t(y)]; }
    const PixelValue& at(int x, int y) const { return mPixels[size_t(x) + size_t(mWidth) * size_t(y)]; }

    // Whether the frame drew points: its EXR then has their layer (points.RGB) too.
    bool hasPoints() const { return mHasPoints; }
    void setHasPoints(bool has) { mHasPoints = has; }

    // Interleaved float channels in the EXR's order (R G B A Z emission.RGB scatter.RGB, then
    // points.RGB when hasPoints), scaled by `exposureScale` (alpha and depth are not).
    static constexpr int kExrChannels = 11;
    int exrChannelCount() const { return mHasPoints ? kExrChannels + 3 : kExrChannels; }
    std::vector<float> exrChannels(float exposureScale) const;
    // 8-bit sRGB of the image composited over its background (alpha 1), 3 channels.
    std::vector<unsigned char> previewSrgb(float exposureScale) const;

private:
    int mWidth, mHeight;
    std::vector<PixelValue> mPixels;
    bool mHasPoints = false;
};

// The sRGB transfer function of IEC 61966-2-1 on a linear value clipped to [0, 1].
float srgbEncode(float linear);

}  // namespace stoke
