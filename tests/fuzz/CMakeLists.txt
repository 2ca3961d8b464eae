# The fuzz targets (tests/fuzz/README.md). With STOKE_FUZZ (clang; ./stoke.sh fuzz) each links
# libFuzzer and the whole build is instrumented for coverage, AddressSanitizer and UBSan. Otherwise
# each links replay_main.cpp and ctest runs it for a few seconds over its seeds, so that every
# target keeps building and running in the normal suite.
set(_seeds_scene "${PROJECT_SOURCE_DIR}/scenes" "${PROJECT_SOURCE_DIR}/tests/scenes")
set(_seeds_render_block ${_seeds_scene})
set(_seeds_gltf "${CMAKE_CURRENT_SOURCE_DIR}/corpus/gltf" "${PROJECT_SOURCE_DIR}/tests/data/arm_wave.gltf")
set(_seeds_obj "${CMAKE_CURRENT_SOURCE_DIR}/corpus/obj" "${PROJECT_SOURCE_DIR}/tests/data/arm_wave_frame12.obj")
set(_seeds_checkpoint "${CMAKE_CURRENT_SOURCE_DIR}/corpus/checkpoint")
set(_seeds_cache "${CMAKE_CURRENT_SOURCE_DIR}/corpus/cache" "${PROJECT_SOURCE_DIR}/tests/data/blender_fire.0024.vdb")

file(WRITE "${CMAKE_BINARY_DIR}/fuzz_seeds.txt" "")
foreach(_target scene:stoke_scene render_block:stoke_render gltf:stoke_anim obj:stoke_anim checkpoint:stoke_sim
    cache:stoke_render)
  string(REPLACE ":" ";" _pair ${_target})
  list(GET _pair 0 _name)
  list(GET _pair 1 _lib)
  if(STOKE_FUZZ)
    add_executable(fuzz_${_name} fuzz_${_name}.cpp)
    target_compile_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${_name} fuzz_${_name}.cpp replay_main.cpp)
    add_test(NAME fuzz_${_name} COMMAND fuzz_${_name} --seconds 3 ${_seeds_${_name}})
    set_tests_properties(fuzz_${_name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
  target_link_libraries(fuzz_${_name} PRIVATE ${_lib} nlohmann_json::nlohmann_json PkgConfig::XXHASH)
  # One line a target, "fuzz_NAME SEED...", for ./stoke.sh fuzz.
  string(REPLACE ";" " " _seed_words "${_seeds_${_name}}")
  file(APPEND "${CMAKE_BINARY_DIR}/fuzz_seeds.txt" "fuzz_${_name} ${_seed_words}\n")
endforeach()
