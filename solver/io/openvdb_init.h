// openvdb::initialize() once per process, before any VDB file is read or written (it registers
// the grid and metadata types those files name). For the .cpp files that use OpenVDB only: the
// header pulls in openvdb.h.
#pragma once

#include <mutex>

#include <openvdb/openvdb.h>

namespace stoke {

inline void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

}  // namespace stoke
