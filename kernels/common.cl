/* Helpers every program shares. FP_CONTRACT is off: a * b + c stays two roundings, as on the host
 * (x86-64 without FMA), so the kernels repeat the CPU backend's bits where their arithmetic does. */
#pragma OPENCL FP_CONTRACT OFF
#ifdef STOKE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
/* The pressure solution is kept in double where the device has it, as on the CPU: in float the
 * true residual b - A x cannot get below about 1e-5 of |b| once x is large (an inflow's potential). */
typedef double stoke_xreal;
#define STOKE_XREAL4 double4
#define STOKE_XCONVERT4 convert_double4
#else
typedef float stoke_xreal;
#define STOKE_XREAL4 float4
#define STOKE_XCONVERT4 convert_float4
#endif

/* Helpers the kernels' hot loops call: PoCL's LLVM left some of them as calls, passing their vector
 * arrays through the stack (a fifth of advection's instructions were spills), so they are forced
 * inline. */
#define STOKE_INLINE inline __attribute__((always_inline))

/* std::min and std::max with their operand order (fmin/fmax treat NaN differently). */
STOKE_INLINE float stoke_min(float a, float b) { return b < a ? b : a; }
STOKE_INLINE float stoke_max(float a, float b) { return a < b ? b : a; }
STOKE_INLINE float stoke_clamp(float v, float lo, float hi) { return v < lo ? lo : (hi < v ? hi : v); }
STOKE_INLINE float stoke_lerp(float a, float b, float t) { return a + t * (b - a); }
STOKE_INLINE int stoke_clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* The samples a work-item owns in a simple per-sample kernel: an x-row (j, k) on CPU devices
 * (STOKE_ROWS, set by the host for every program; ClRuntime::samples gives the range), else one
 * sample (i, j, k). The body follows as a statement using i, j and k. */
#if STOKE_ROWS
#define STOKE_EACH(SX)                                                                                \
    const int j = get_global_id(0), k = get_global_id(1);                                             \
    for (int i = 0; i < (SX); ++i)
#else
#define STOKE_EACH(SX)                                                                                \
    const int j = get_global_id(1), k = get_global_id(2);                                             \
    for (int i = get_global_id(0); i < (SX); i += (SX))
#endif

/* A per-face kernel's start: the face (i, j, k) of component AXIS (a literal), its index f, and the
 * two cells beside it, lo and hi (a domain face's one inside cell twice). */
#define STOKE_FACE_CELLS(AXIS)                                                                        \
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);                       \
    const int iL = AXIS == 0 ? max(i - 1, 0) : i, iH = AXIS == 0 ? min(i, STOKE_NX - 1) : i;          \
    const int jL = AXIS == 1 ? max(j - 1, 0) : j, jH = AXIS == 1 ? min(j, STOKE_NY - 1) : j;          \
    const int kL = AXIS == 2 ? max(k - 1, 0) : k, kH = AXIS == 2 ? min(k, STOKE_NZ - 1) : k;          \
    const size_t lo = stoke_linear_index(iL, jL, kL, STOKE_NX, STOKE_NY);                             \
    const size_t hi = stoke_linear_index(iH, jH, kH, STOKE_NX, STOKE_NY);                             \
    const size_t f = stoke_face_index(AXIS, i, j, k, STOKE_NX, STOKE_NY);
