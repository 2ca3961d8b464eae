// Deterministic parallel loops over TBB. Work is split into fixed chunks that do not depend on
// the thread count, and reductions combine chunk results in a fixed order, so the same inputs give
// the same bytes with any number of threads (determinism standard).
#pragma once

#include <cstddef>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace stoke {

// Calls body(k) for k in [0, n), each k once, in parallel. Use it over z-slices (or rows) of a grid.
template <typename Body>
void parallelFor(int n, const Body& body)
{
    tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) {
        for (int k = r.begin(); k != r.end(); ++k) body(k);
    });
}

// Calls body(begin, end) for the consecutive chunks of `chunk` items that cover [0, n), in
// parallel: a loop over particles. The chunks do not depend on the thread count.
template <typename Body>
void parallelForChunks(size_t n, size_t chunk, const Body& body)
{
    parallelFor(int((n + chunk - 1) / chunk), [&](int c) {
        const size_t begin = size_t(c) * chunk;
        body(begin, begin + chunk < n ? begin + chunk : n);
    });
}

// Sum over k in [0, n) of body(k) (a double), in parallel, combined in index order so the result
// does not depend on the thread count.
template <typename Body>
double deterministicSum(int n, const Body& body)
{
    std::vector<double> partial(size_t(n > 0 ? n : 0), 0.0);
    parallelFor(n, [&](int k) { partial[size_t(k)] = body(k); });
    double s = 0.0;
    for (double p : partial) s += p;
    return s;
}

// Maximum over k in [0, n) of body(k) (a double); exact, so order does not matter.
template <typename Body>
double parallelMax(int n, const Body& body, double init = 0.0)
{
    std::vector<double> partial(size_t(n > 0 ? n : 0), init);
    parallelFor(n, [&](int k) { partial[size_t(k)] = body(k); });
    double m = init;
    for (double p : partial) m = p > m ? p : m;
    return m;
}

}  // namespace stoke
