cmake_minimum_required(VERSION 3.25)
# C is required: Debian's VTK (pulled in by PCL's CMake config) needs MPI::MPI_C at generate time.
project(fvg VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Set before find_package(CGAL), which otherwise warns about a non-Release build.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(FVG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FVG_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FVG_TSAN "Build with ThreadSanitizer" OFF)
option(FVG_BUILD_PYTHON "Build the Python module (python/, pybind11)" ON)
option(FVG_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/asan.sh)" OFF)
option(FVG_FUZZ "Build the fuzz targets with libFuzzer (clang; scripts/fuzz.sh)" OFF)
# The CPU builds of the fast compression's vectorised loops (libs/recon/src/polar_table.h):
# v4 = AVX-512 and AVX2 clones beside the generic one, v3 = AVX2 only (how a CPU without AVX-512
# runs them), none = the generic build only.
set(FVG_SIMD_CLONES "v4" CACHE STRING "Vectorised clones of the fast compression's loops: v4, v3 or none")
set_property(CACHE FVG_SIMD_CLONES PROPERTY STRINGS v4 v3 none)
if(NOT FVG_SIMD_CLONES MATCHES "^(v4|v3|none)$")
  message(FATAL_ERROR "FVG_SIMD_CLONES must be v4, v3 or none (got '${FVG_SIMD_CLONES}')")
endif()

# Never -march=native: Debian's PCL is built with 16-byte Eigen alignment (see docs/architecture.md).
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(FVG_TSAN)
  add_compile_options(-fsanitize=thread -g -O1)
  add_link_options(-fsanitize=thread)
endif()
if(FVG_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
  # Eigen allocates with its own 16-byte alignment offset when GCC's AddressSanitizer is on, and
  # with plain malloc otherwise; the prebuilt libraries (Ceres, PCL) carry the plain copies of
  # its inline allocator, which the linker may pick for our calls, and our frees then read the
  # offset that was never written (a heap-buffer-overflow report in the planner). malloc is
  # 16-byte aligned under AddressSanitizer too, so Eigen is told so, as in the prebuilt libraries.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # Uninstrumented programs that load an instrumented module (the Python interpreter) need the
  # sanitizer runtimes preloaded; CPython (and Snakemake) keep objects alive at exit on purpose,
  # so leaks are not checked there. FVG_SANITIZED_INTERPRETER_ENV: the tests' environment for them.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE _fvg_libasan
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE _fvg_libubsan
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(FVG_SANITIZER_PRELOAD "${_fvg_libasan}:${_fvg_libubsan}")
  set(FVG_SANITIZED_INTERPRETER_ENV "LD_PRELOAD=${FVG_SANITIZER_PRELOAD}"
      "ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=0:detect_stack_use_after_return=0")
endif()
if(FVG_FUZZ)
  # Every library the readers use is instrumented for coverage; FVG_FUZZING makes fvg::NameFailures
  # let library exceptions through, so the fuzzer reports them.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(FVG_FUZZING)
endif()

# GNU gold links the executables 3-4x faster than ld.bfd (each pulls in PCL, VTK, CGAL and Ceres).
option(FVG_USE_GOLD "Link with GNU gold when the compiler is GCC and gold works" ON)
if(FVG_USE_GOLD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=gold" FVG_HAVE_GOLD)
  if(FVG_HAVE_GOLD)
    add_link_options(-fuse-ld=gold)
  endif()
endif()

# A launcher given on the command line (e.g. a timing wrapper) wins over ccache.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Unity builds: each target's light sources are compiled in batches, so the common headers
# (Eigen, nlohmann-json, OpenCV, gtest, CLI11) are parsed once per batch instead of once per file.
# The heavy template units (CGAL, PCL, Ceres) stay alone (SKIP_UNITY_BUILD_INCLUSION in their
# library's CMakeLists.txt), as does every source with its own compile options; they dominate an
# incremental rebuild and would otherwise drag their batch along.
option(FVG_UNITY_BUILD "Compile each target's light sources in unity batches" ON)
if(FVG_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(PCL 1.13 REQUIRED COMPONENTS common features kdtree search)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_library(QHULL_R_LIB qhull_r REQUIRED)
find_path(QHULL_INCLUDE_DIR libqhull_r/libqhull_r.h REQUIRED)

include(cmake/FvgHelpers.cmake)

if(FVG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(FVG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Source of the shared datasets used by tests (read-only; tests skip when it is absent).
set(FVG_SHARED_DATASETS "${CMAKE_SOURCE_DIR}/../shared/datasets" CACHE PATH "Shared real datasets")
set(FVG_SOURCE_DATASETS "${CMAKE_SOURCE_DIR}/datasets")

# One library per stage or concern; each folder is optional so the tree builds while it grows.
foreach(lib core io import sim silhouette recon hull methods eval hand grasp calib pipeline figures app)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/libs/${lib}/CMakeLists.txt")
    add_subdirectory(libs/${lib})
  endif()
endforeach()
add_subdirectory(apps)
if(FVG_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(FVG_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# The CMake package (docs/package.md): libraries, headers, apps, the default hand.
install(DIRECTORY datasets/hands DESTINATION ${CMAKE_INSTALL_DATADIR}/fvg)
fvg_install_package()
