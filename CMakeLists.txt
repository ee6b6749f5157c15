cmake_minimum_required(VERSION 3.22)
# C as well as C++: PCL's io pulls Debian's VTK config, which asks for MPI's C component.
project(twinbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TWINBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TWINBENCH_CLI_TESTS "Build the command line's end-to-end tests too" ON)
option(TWINBENCH_SANITIZE "Build with ASan and UBSan" OFF)

# The Python module (python/, pybind11): the static libraries it links are built
# position-independent. Not in the sanitizer build (an instrumented module needs the
# sanitizer runtime preloaded into python).
option(TWINBENCH_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)
if(TWINBENCH_PYTHON AND NOT TWINBENCH_SANITIZE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # Debian's interpreter, whose numpy and pytest setup.sh installs (not another python3
  # first on PATH).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
endif()

# Per-target warnings (STYLE.md: -Wall -Wextra, -Werror once clean).
function(twinbench_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
endfunction()
# The sanitizer build (tools/sanitize.sh, run by CI): ASan and UBSan at -O1 with line
# tables, asserts on (build type Debug), every UB report fatal.
if(TWINBENCH_SANITIZE)
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen allocates its blocks by hand-aligned malloc under ASan, by plain malloc in the
  # libraries built without it (PCL): a block one side allocates, the other frees. Plain
  # malloc on both sides (ASan's is 16-byte aligned; Eigen asserts it).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# The fuzz targets' libFuzzer programs (tests/fuzz/, tools/fuzz.sh): clang, every library
# instrumented for coverage. The sanitizer job builds them in its tree.
option(TWINBENCH_FUZZ "Build the libFuzzer programs (clang; with TWINBENCH_SANITIZE)" OFF)
if(TWINBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT TWINBENCH_SANITIZE)
    message(FATAL_ERROR "TWINBENCH_FUZZ needs clang (CXX=clang++) and TWINBENCH_SANITIZE=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Dependencies: Debian packages only (tools/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
# Name PCL's components: pcl_visualization would bring VTK and libGL, which clash with OSMesa.
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features keypoints registration
             search kdtree sample_consensus)
find_package(nanoflann REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# NLopt's C++ interface has its own config package (plain NLopt finds only the C library).
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
find_package(Ceres 2.1 REQUIRED)
find_package(mujoco REQUIRED)
find_package(urdfdom REQUIRED)
# urdfdom reports parse errors through console_bridge; sim/urdf_tree.cpp collects them.
find_package(console_bridge REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# TinyXML (urdfdom's own XML library): sim/urdf_tree.cpp rewrites a URDF's joint origins.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
# MPI (Debian's OpenMPI, installed by tools/setup.sh) runs a study's twins on many ranks;
# without it the study verb runs on threads.
option(TWINBENCH_WITH_MPI "Build the study verb's MPI runner when MPI is found" ON)
if(TWINBENCH_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()

# Where the models and scenarios live, for the tools' defaults and the tests.
set(TWINBENCH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(tools)
if(TWINBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TWINBENCH_PYTHON AND NOT TWINBENCH_SANITIZE)
  add_subdirectory(python)
endif()
