/* The parameter blocks the host hands to kernels (by value or in a __constant buffer), defined once
 * for both: the host's C++ and the kernels' OpenCL C lay each out from this one text, and the test
 * OpenClRuntime.ParameterBlocksHaveTheHostLayout compares every size and field offset the device
 * reports with the host's (CNanoVDB's pattern; STYLE.md, "A formula once"). Every field is 4 bytes
 * wide and 4-aligned, so no compiler has a reason to pad. Valid C99, C++17 and OpenCL C;
 * kernels/layout.h comes first on the device (stoke_u32). */
#ifndef STOKE_KERNELS_PARAMS_H
#define STOKE_KERNELS_PARAMS_H

#ifndef __OPENCL_VERSION__
#include "layout.h"
#endif

/* A scene shape the device measures distances to (kernels/shape_distance.h; Shape::block,
 * solver/core/shape.h, fills it).
 * type: 0 sphere, 1 box, 2 capsule. */
typedef struct {
    float cx, cy, cz, radius;     /* sphere; radius also the capsule's */
    float minx, miny, minz, pad0; /* box; the capsule's end point a */
    float maxx, maxy, maxz, pad1; /* box; the capsule's end point b */
    int type, pad2, pad3, pad4;
} StokeShape;

/* One gas source for one substep (kernels/sources.cl; solver/cl/cl_sources.cpp fills it). */
typedef struct {
    StokeShape shape;
    float ox, oy, oz, dx;                      /* the grid: origin (m), voxel size (m) */
    float density, fuel, temperature, ambient; /* rates (1/s), the source's and the ambient kelvin */
    float amplitude, scale, noiseTime, dt;     /* the noise (kernels/noise.h) and the substep (s) */
    int surface, hasTemperature, hasFuel;
    stoke_u32 seed;
} StokeSource;

/* A rigid collider's pose as the liquid's kernels read it (kernels/flip.cl's stoke_posed_distance;
 * ClLiquidSolver::uploadColliders writes it): STOKE_POSE_REALS reals a collider, in the device's
 * stoke_real (double with fp64, else float), so an array rather than a struct: the translation,
 * the rotation quaternion (w, x, y, z), the scale, the smallest |scale| and a pad. */
enum {
    STOKE_POSE_T = 0,
    STOKE_POSE_Q = 3,
    STOKE_POSE_S = 7,
    STOKE_POSE_MIN_SCALE = 10,
    STOKE_POSE_REALS = 12
};

/* The liquid's grid (kernels/flip.cl, kernels/liquid_surface.cl): origin (m) and voxel size (m). */
typedef struct {
    float ox, oy, oz, h;
} StokeLiquidGrid;

/* The constants of one ember substep (kernels/embers.cl and solver/sim/embers.cpp's step; both get
 * them from emberSubstep in solver/sim/embers.h). */
typedef struct {
    float h;                           /* dt, s */
    float h2, h3;                      /* the stage offsets h/2 and 3h/4 */
    float w1, w2, w3;                  /* Ralston's weights times h: 2h/9, 3h/9, 4h/9 */
    float drag;                        /* 1/s */
    float bx, by, bz;                  /* buoyancy * up, m/s^2 per kelvin */
    float ambientK;
    float decayHalf, decay34, decayFull; /* exp(-c t) at t = h/2, 3h/4, h */
    float deathK;
    float minX, minY, minZ, maxX, maxY, maxZ; /* the domain (m) */
} StokeEmberSubstep;

/* Each block's fields, for the layout test: X(block, field) once per field, in order. */
#define STOKE_PARAM_FIELDS(X)                                                                         \
    X(StokeShape, cx) X(StokeShape, cy) X(StokeShape, cz) X(StokeShape, radius) X(StokeShape, minx)   \
    X(StokeShape, miny) X(StokeShape, minz) X(StokeShape, pad0) X(StokeShape, maxx)                   \
    X(StokeShape, maxy) X(StokeShape, maxz) X(StokeShape, pad1) X(StokeShape, type)                   \
    X(StokeShape, pad2) X(StokeShape, pad3) X(StokeShape, pad4)                                       \
    X(StokeSource, shape) X(StokeSource, ox) X(StokeSource, oy) X(StokeSource, oz) X(StokeSource, dx) \
    X(StokeSource, density) X(StokeSource, fuel) X(StokeSource, temperature)                          \
    X(StokeSource, ambient) X(StokeSource, amplitude) X(StokeSource, scale)                           \
    X(StokeSource, noiseTime) X(StokeSource, dt) X(StokeSource, surface)                              \
    X(StokeSource, hasTemperature) X(StokeSource, hasFuel) X(StokeSource, seed)                       \
    X(StokeLiquidGrid, ox) X(StokeLiquidGrid, oy) X(StokeLiquidGrid, oz) X(StokeLiquidGrid, h)        \
    X(StokeEmberSubstep, h) X(StokeEmberSubstep, h2) X(StokeEmberSubstep, h3)                         \
    X(StokeEmberSubstep, w1) X(StokeEmberSubstep, w2) X(StokeEmberSubstep, w3)                        \
    X(StokeEmberSubstep, drag) X(StokeEmberSubstep, bx) X(StokeEmberSubstep, by)                      \
    X(StokeEmberSubstep, bz) X(StokeEmberSubstep, ambientK) X(StokeEmberSubstep, decayHalf)           \
    X(StokeEmberSubstep, decay34) X(StokeEmberSubstep, decayFull) X(StokeEmberSubstep, deathK)        \
    X(StokeEmberSubstep, minX) X(StokeEmberSubstep, minY) X(StokeEmberSubstep, minZ)                  \
    X(StokeEmberSubstep, maxX) X(StokeEmberSubstep, maxY) X(StokeEmberSubstep, maxZ)
/* And the blocks, for their sizes. */
#define STOKE_PARAM_BLOCKS(X) X(StokeShape) X(StokeSource) X(StokeLiquidGrid) X(StokeEmberSubstep)

#endif
