// A pinhole camera: position, look-at point, up vector and vertical field of view, as in pbrt-v4's
// PerspectiveCamera. Raster space has x to the right and y down, pixel (i, j) covering
// [i, i + 1) x [j, j + 1); the centre of the image is (width / 2, height / 2), whose ray passes
// through the look-at point. Camera space follows OpenEXR's convention (x right, y up, looking
// down -z), which the EXR header's worldToCamera matrix uses.
#pragma once

#include <array>

#include "solver/core/vec3.h"

namespace stoke {

struct Ray {
    Vec3 origin;
    Vec3 dir;  // unit length
};

class Camera {
public:
    // Throws std::invalid_argument when position == lookAt or up is parallel to the view.
    Camera(const Vec3& position, const Vec3& lookAt, const Vec3& up, float fovDegVertical, int width,
           int height);

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    float fovDeg() const { return mFovDeg; }
    // The angle one pixel spans at the image's centre, radians.
    float pixelAngle() const { return 2.f * mTanHalf / float(mHeight); }
    const Vec3& position() const { return mPosition; }
    const Vec3& forward() const { return mForward; }
    const Vec3& lookAt() const { return mLookAt; }

    // The ray through raster point (x, y), in world space.
    Ray ray(float x, float y) const;

    // Row-major 4x4 matrices in Imath's row-vector convention (p' = p M), as OpenEXR stores them.
    std::array<float, 16> worldToCamera() const;
    // World to normalised device coordinates: x and y in [-1, 1] across the image's vertical
    // extent scaled by the aspect, after the perspective divide (OpenEXR's worldToNDC).
    std::array<float, 16> worldToNdc() const;

private:
    Vec3 mPosition, mLookAt, mForward, mRight, mUp;
    float mFovDeg;
    float mTanHalf;  // tan(fov / 2)
    int mWidth, mHeight;
};

// A camera that frames the box [lo, hi]: looking at its centre from +z (along -z), far enough
// that the box's bounding sphere fits the narrower of the two fields of view, with `up` up.
Camera framingCamera(const Vec3& lo, const Vec3& hi, const Vec3& up, float fovDegVertical, int width,
                     int height);

}  // namespace stoke
