cmake_minimum_required(VERSION 3.22)
project(shearband VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)
# AddressSanitizer and UndefinedBehaviorSanitizer over every target (scripts/sanitize.sh runs
# the whole suite on such a build); any undefined behaviour stops the program.
option(SHEARBAND_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(SHEARBAND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer builds (clang only, scripts/fuzz.sh): every target instrumented for coverage and
# checked by ASan and UBSan; the fuzz targets link with libFuzzer's main.
option(SHEARBAND_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)
if(SHEARBAND_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(GSL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Catch2 2 REQUIRED)
find_path(FCCP_INCLUDE_DIR libfccp/csv.h REQUIRED)
find_package(Threads REQUIRED)

# The git commit is baked into --version; a build outside a checkout says "unknown".
execute_process(
  COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE SHEARBAND_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHEARBAND_GIT_COMMIT)
  set(SHEARBAND_GIT_COMMIT "unknown")
endif()

# Layers in the dependency order of DESIGN.md §1 (README: Layout). Each layer globs its own
# sources so that adding a file does not mean editing the build.
include(cmake/ShearbandLayer.cmake)
add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(config)
add_subdirectory(io)
add_subdirectory(verification)
add_subdirectory(driver)
add_subdirectory(calibration)
add_subdirectory(sph)
add_subdirectory(app)
add_subdirectory(cli)

option(SHEARBAND_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
find_package(benchmark QUIET)
if(SHEARBAND_BENCHMARKS AND benchmark_FOUND)
  add_subdirectory(bench)
endif()

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)
