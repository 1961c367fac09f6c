cmake_minimum_required(VERSION 3.25)
project(monolss VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MONOLSS_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(MONOLSS_BUILD_BENCH "Build the benchmarks" ON)
option(MONOLSS_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(MONOLSS_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(BUILD_SHARED_LIBS "Shared libraries (with SONAMEs), as `cmake --install` and the .deb ship them" ON)
option(MONOLSS_WITH_PYTHON "Build the Python module (pybind11), when pybind11 is found" ON)
option(MONOLSS_WITH_TORCH "Build training (nn/train, monolss-train): the only part that needs LibTorch" ON)

# Installed programs find the installed libraries beside them (PREFIX/bin -> PREFIX/lib).
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(MONOLSS_BUILD_FUZZERS)
  # Coverage instrumentation for everything the fuzz targets reach.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MONOLSS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-sign-compare)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# imgcodecs only in tests and benchmarks, as the reference decoder: the programs read and write
# images with libpng and libjpeg (core/image_io.h), which start ~90 ms faster.
# calib3d: lens undistortion (nn/detect); videoio: reading and writing videos (apps).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)  # here: tests link it too
find_package(yaml-cpp REQUIRED)  # train configs, camera YAML files
find_package(OpenMP REQUIRED COMPONENTS CXX)  # oneDNN's threading runtime, and the engine's beside it
# Debian's libzip CMake config references tools that are not installed; pkg-config works.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
if(MONOLSS_WITH_TORCH)
  find_package(Torch REQUIRED)  # here: its imported targets must be visible to nn, tests and bench
endif()

# Library headers are included as "monolss/core/...", "monolss/geometry/...", "monolss/nn/...", the
# form they have once installed (PREFIX/include/monolss/...). In the build tree that prefix is a
# link to the source directory. Programs, tests and benchmarks also include "apps/...", "tests/...".
set(MONOLSS_INCLUDE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/include/monolss SYMBOLIC)
set(MONOLSS_PUBLIC_INCLUDES $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include> $<INSTALL_INTERFACE:include>)
# The headers a user of the libraries includes (installed, and each compiled on its own by the
# tests): everything in core/, geometry/, nn/ and apps/pipeline/ but internal/ folders (and
# training's LibTorch half without MONOLSS_WITH_TORCH).
file(GLOB_RECURSE MONOLSS_PUBLIC_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     core/*.h geometry/*.h nn/*.h apps/pipeline/*.h)
list(FILTER MONOLSS_PUBLIC_HEADERS EXCLUDE REGEX "/internal/")
if(NOT MONOLSS_WITH_TORCH)
  list(FILTER MONOLSS_PUBLIC_HEADERS EXCLUDE REGEX "^nn/train/[^/]+\\.h$")
endif()

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(nn)
add_subdirectory(apps)
# The Python module (apps/python): not in sanitizer or fuzz builds, whose runtimes an ordinary
# interpreter does not load.
if(MONOLSS_WITH_PYTHON AND NOT MONOLSS_SANITIZE AND NOT MONOLSS_BUILD_FUZZERS)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with python3-numpy and python3-pytest
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(apps/python)
  else()
    message(STATUS "pybind11 not found: the Python module is not built (install pybind11-dev)")
  endif()
endif()

if(MONOLSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MONOLSS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MONOLSS_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/monolss_install.cmake)
