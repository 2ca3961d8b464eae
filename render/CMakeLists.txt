# The volume raymarcher: reads VDB caches, writes EXR frames, PNG previews and a flipbook, and
# compares images (`stoke render`, `stoke compare`). OpenVDB and OpenImageIO stay inside the .cpp
# files, so the headers build fast for the app and the tests.
add_library(stoke_render STATIC
  blackbody.cpp
  camera.cpp
  collider_surface.cpp
  exr_output.cpp
  film.cpp
  fire_light.cpp
  ground_surface.cpp
  image_compare.cpp
  level_set_tracer.cpp
  lighting.cpp
  liquid_surface.cpp
  points_surface.cpp
  raymarcher.cpp
  render_bench.cpp
  render_job.cpp
  smoke_transmittance.cpp
  surface_combiner.cpp
  synthetic_volume.cpp
  render_settings.cpp
  volume_grid.cpp)
target_link_libraries(stoke_render
  PUBLIC stoke_core
  PRIVATE OpenVDB::openvdb OpenImageIO::OpenImageIO TBB::tbb nlohmann_json::nlohmann_json stoke_io stoke_json)
target_compile_definitions(stoke_render PRIVATE STOKE_VERSION="${PROJECT_VERSION}")
