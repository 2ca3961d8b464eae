# The OpenCL backend (issue 5): the runtime wrapper, the device solver and its kernels. The kernels
# live as .cl files in kernels/ and are embedded into the library at build time as string
# literals (cmake/StokeEmbedKernels.cmake), so the binary needs no kernel files at run time.
# Without an OpenCL library the backend is left out of the build (STOKE_HAVE_OPENCL is OFF).
find_package(OpenCL)
if(NOT OpenCL_FOUND)
  message(STATUS "stoke: no OpenCL library found; the OpenCL backend is not built")
  set(STOKE_HAVE_OPENCL OFF)
  return()
endif()
set(STOKE_HAVE_OPENCL ON)

# Every embedded file, explicitly (STYLE.md: no globbed sources). The .h files are shared with the
# host (STYLE.md, "A formula once").
set(STOKE_KERNEL_FILES
  kernels/layout.h
  kernels/common.cl
  kernels/layout_check.cl
  kernels/reduce.cl
  kernels/random.h
  kernels/noise.h
  kernels/params.h
  kernels/shape_distance.h
  kernels/sources.cl
  kernels/particle_bins.cl
  kernels/flip.cl
  kernels/liquid_surface.cl
  kernels/colliders.cl
  kernels/advection.cl
  kernels/forces.cl
  kernels/viscosity.cl
  kernels/combustion.cl
  kernels/embers.cl
  kernels/vorticity.cl
  kernels/divergence.cl
  kernels/pressure.cl
  kernels/multigrid.cl
  kernels/projection.cl
  kernels/triad.cl)
set(_stoke_kernel_paths "")
foreach(_f IN LISTS STOKE_KERNEL_FILES)
  list(APPEND _stoke_kernel_paths "${CMAKE_CURRENT_SOURCE_DIR}/${_f}")
endforeach()
string(REPLACE ";" "|" _stoke_kernel_arg "${_stoke_kernel_paths}")
set(STOKE_KERNELS_CPP "${CMAKE_CURRENT_BINARY_DIR}/generated/stoke_kernel_sources.cpp")
add_custom_command(
  OUTPUT "${STOKE_KERNELS_CPP}"
  COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${STOKE_KERNELS_CPP}" "-DINPUTS=${_stoke_kernel_arg}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/StokeEmbedKernels.cmake"
  DEPENDS ${_stoke_kernel_paths} "${CMAKE_CURRENT_SOURCE_DIR}/cmake/StokeEmbedKernels.cmake"
  COMMENT "Embedding the OpenCL kernels"
  VERBATIM)

add_library(stoke_cl STATIC
  solver/cl/cl_runtime.cpp
  solver/cl/cl_reduce.cpp
  solver/cl/cl_sources.cpp
  solver/cl/cl_colliders.cpp
  solver/cl/cl_advection.cpp
  solver/cl/cl_forces.cpp
  solver/cl/cl_viscosity.cpp
  solver/cl/cl_combustion.cpp
  solver/cl/cl_embers.cpp
  solver/cl/cl_pressure.cpp
  solver/cl/cl_liquid_particles.cpp
  solver/cl/cl_liquid_solver.cpp
  solver/cl/cl_smoke_solver.cpp
  solver/cl/cl_bench.cpp
  "${STOKE_KERNELS_CPP}")
# CL/opencl.hpp fails with target 300 / minimum 120 (docs/toolchain.md); 120/120 runs on every
# OpenCL 1.2+ driver, PoCL and the GPU vendors' alike.
target_compile_definitions(stoke_cl PUBLIC CL_TARGET_OPENCL_VERSION=120 CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS STOKE_HAVE_OPENCL=1)
target_link_libraries(stoke_cl PUBLIC stoke_core stoke_scene stoke_pressure stoke_transport stoke_sim OpenCL::OpenCL)

# A tuning tool outside the default build: per-kernel device times (OpenCL profiling events) of
# the standard smoke or fire step on both backends. `cmake --build B --target stoke_cl_profile`.
add_executable(stoke_cl_profile EXCLUDE_FROM_ALL solver/cl/cl_profile_main.cpp)
target_link_libraries(stoke_cl_profile PRIVATE stoke_cl)
