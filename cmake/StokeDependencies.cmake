# Finds the libraries stoke builds on (Debian 12 packages; stoke.sh installs them). The order matters:
# OpenVDB's find module folder also holds its own FindTBB and FindOpenEXR, so the config packages are
# found first and that folder is added to the module path only afterwards (docs/toolchain.md).
find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
# xxHash (libxxhash-dev): the checkpoints' checksum. Debian ships a pkg-config file, no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
if(STOKE_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()

# FindOpenVDB needs Boost iostreams, which libopenvdb-dev does not pull in.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB" "/usr/lib/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)

# OpenImageIO (the renderer's EXR/PNG output and `stoke compare`). Debian's exported target lists
# /usr/include/opencv4 among its include directories even when OpenCV is not installed, and CMake
# refuses a target with a non-existent include path, so entries that do not exist are dropped.
find_package(OpenImageIO CONFIG REQUIRED)
foreach(_stoke_oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${_stoke_oiio_target})
    foreach(_stoke_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
      get_target_property(_stoke_dirs ${_stoke_oiio_target} ${_stoke_prop})
      if(_stoke_dirs)
        set(_stoke_kept "")
        foreach(_stoke_dir IN LISTS _stoke_dirs)
          if(EXISTS "${_stoke_dir}")
            list(APPEND _stoke_kept "${_stoke_dir}")
          endif()
        endforeach()
        set_target_properties(${_stoke_oiio_target} PROPERTIES ${_stoke_prop} "${_stoke_kept}")
      endif()
    endforeach()
  endif()
endforeach()
