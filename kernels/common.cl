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
