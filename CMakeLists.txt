# stoke: an offline fire, smoke and water solver. See README.md.
cmake_minimum_required(VERSION 3.22)
project(stoke VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(STOKE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STOKE_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(StokeDependencies)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# ./stoke.sh test --sanitize (README, "Tests"): AddressSanitizer and UndefinedBehaviorSanitizer in a
# build folder of their own. Any UB report stops the test that made it.
option(STOKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(STOKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# ./stoke.sh fuzz (tests/fuzz/README.md): clang's libFuzzer, with every library instrumented for
# coverage and built with AddressSanitizer and UBSan, in build-fuzz/.
option(STOKE_FUZZ "Build the fuzz targets with libFuzzer (clang only)" OFF)
if(STOKE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STOKE_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# sqrt without errno: the same IEEE results, but inline, so loops with a sqrt vectorise. (Not
# -ffast-math: NaN checks and bitwise determinism depend on IEEE behaviour.)
add_compile_options(-fno-math-errno)

# --- solver modules: one library each, so that a change in one rebuilds only its dependents ----
add_library(stoke_core STATIC
  solver/core/shape.cpp
  solver/core/tile_index.cpp
  solver/core/field_scan.cpp)
target_include_directories(stoke_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(stoke_core PUBLIC TBB::tbb)

# The JSON reading layer of the files people write (the scene, its render block): its own library,
# so that the renderer links it without the scene loader and neither pulls in OpenVDB with stoke_io.
add_library(stoke_json STATIC
  solver/io/json_reader.cpp)
target_link_libraries(stoke_json PUBLIC stoke_core nlohmann_json::nlohmann_json)

# The scene loader: the top level in scene_loader.cpp, one scene_*.cpp file a block of the scene.
add_library(stoke_scene STATIC
  solver/sim/scene.cpp
  solver/sim/scene_loader.cpp
  solver/sim/scene_animation.cpp
  solver/sim/scene_colliders.cpp
  solver/sim/scene_domain.cpp
  solver/sim/scene_fire.cpp
  solver/sim/scene_gas.cpp
  solver/sim/scene_liquid.cpp
  solver/sim/scene_output.cpp
  solver/sim/scene_pressure.cpp
  solver/sim/scene_shapes.cpp
  solver/sim/scene_sources.cpp
  solver/sim/scene_sparse.cpp
  solver/sim/scene_time.cpp
  solver/sim/scene_upres.cpp)
# scene.h aggregates the settings each module keeps beside its code, so the scene links them all.
target_link_libraries(stoke_scene PUBLIC stoke_core stoke_anim stoke_io stoke_pressure stoke_transport
  PRIVATE stoke_json nlohmann_json::nlohmann_json)

add_library(stoke_pressure STATIC
  solver/step/pressure.cpp
  solver/step/pcg_mic0.cpp
  solver/step/multigrid.cpp)
target_link_libraries(stoke_pressure PUBLIC stoke_core)

add_library(stoke_transport STATIC
  solver/step/advection.cpp
  solver/step/combustion.cpp
  solver/step/dissipation.cpp
  solver/step/tile_activity.cpp
  solver/step/sparse_grid.cpp
  solver/step/sparse_advection.cpp
  solver/step/tile_bricks.cpp
  solver/step/sparse_forces.cpp
  solver/step/sparse_projection.cpp
  solver/step/tiled_poisson.cpp
  solver/step/sparse_viscosity.cpp
  solver/step/tile_box.cpp
  solver/step/forces.cpp
  solver/step/viscosity.cpp
  solver/step/curl_noise_rows.cpp
  solver/step/wavelet_noise.cpp
  solver/step/wavelet_turbulence.cpp
  solver/step/wavelet_sweep.cpp)
target_link_libraries(stoke_transport PUBLIC stoke_core stoke_pressure)

# Animated meshes: glTF rigs (tinygltf), OBJ, keyframe samplers and linear-blend skinning.
add_library(stoke_anim STATIC
  solver/anim/clip_sampler.cpp
  solver/anim/gltf_rig.cpp
  solver/anim/obj_mesh.cpp
  solver/anim/skinning.cpp
  solver/anim/keyframes.cpp)
target_link_libraries(stoke_anim PUBLIC stoke_core PRIVATE TinyGLTF::TinyGLTF)

add_library(stoke_io STATIC
  solver/io/atomic_file.cpp
  solver/io/file_writer.cpp
  solver/io/digest_trailer.cpp
  solver/io/output_lock.cpp
  solver/io/obj_writer.cpp
  solver/io/level_set_mesh.cpp
  solver/io/vdb_cache.cpp
  solver/io/vdb_points.cpp
  solver/io/vdb_structure.cpp
  solver/io/vdb_tree_check.cpp)
target_link_libraries(stoke_io PUBLIC stoke_core PRIVATE OpenVDB::openvdb PkgConfig::XXHASH)

add_library(stoke_sim STATIC
  solver/sim/bench_scenes.cpp
  solver/sim/collider.cpp
  solver/sim/mesh_collider.cpp
  solver/sim/mesh_sdf.cpp
  solver/sim/emitter.cpp
  solver/sim/embers.cpp
  solver/sim/stage.cpp
  solver/sim/gas_stages.cpp
  solver/sim/step_lists.cpp
  solver/sim/sparse_activity.cpp
  solver/sim/smoke_solver.cpp
  solver/sim/gas_upres.cpp
  solver/sim/sparse_smoke_solver.cpp
  solver/sim/checkpoint.cpp
  solver/sim/simulation.cpp
  solver/liquid/collider_liquid_emission.cpp
  solver/liquid/flip_transfer.cpp
  solver/liquid/liquid_solver.cpp
  solver/liquid/liquid_stages.cpp
  solver/liquid/liquid_seeding.cpp
  solver/liquid/liquid_checkpoint.cpp
  solver/liquid/liquid_particles.cpp
  solver/liquid/liquid_surface.cpp
  solver/liquid/particle_bins.cpp
  solver/liquid/velocity_extrapolation.cpp
  solver/liquid/whitewater.cpp)
target_link_libraries(stoke_sim PUBLIC stoke_core stoke_scene stoke_anim stoke_pressure stoke_transport stoke_io
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(stoke_sim PRIVATE STOKE_VERSION="${PROJECT_VERSION}")

add_subdirectory(render)

# --- the command line --------------------------------------------------------------------------
# stoke farm's Slurm plumbing, also compiled into test_farm (tests/CMakeLists.txt).
set(STOKE_FARM_SOURCES
  app/farm/batch_script.cpp
  app/farm/farm_status.cpp
  app/farm/job_record.cpp
  app/farm/process.cpp
  app/farm/slurm.cpp
  app/farm/wedge.cpp)
add_executable(stoke
  app/main.cpp
  app/cmd_sim.cpp
  app/cmd_bench.cpp
  app/cmd_render.cpp
  app/progress.cpp
  app/render_request.cpp
  app/backend.cpp
  app/bench.cpp
  app/bench_collider.cpp
  app/bench_sparse.cpp
  app/bench_timing.cpp
  app/bench_upres.cpp
  app/cmd_farm.cpp
  ${STOKE_FARM_SOURCES})
target_link_libraries(stoke PRIVATE stoke_core stoke_anim stoke_io stoke_scene stoke_sim stoke_render CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_definitions(stoke PRIVATE STOKE_VERSION="${PROJECT_VERSION}" STOKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(stoke PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

if(STOKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- the OpenCL backend (issue 5) ---------------------------------------------------------------
include(cmake/StokeOpenCL.cmake)
if(STOKE_HAVE_OPENCL)
  target_sources(stoke PRIVATE app/cmd_devices.cpp)
  target_link_libraries(stoke PRIVATE stoke_cl)
endif()

# --- micro-benchmarks (Google Benchmark) ------------------------------------------------------
if(STOKE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(stage_bench benchmarks/stage_bench.cpp)
    target_link_libraries(stage_bench PRIVATE stoke_transport stoke_pressure benchmark::benchmark)
    set_target_properties(stage_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
  endif()
endif()
