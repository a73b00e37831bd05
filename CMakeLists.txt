cmake_minimum_required(VERSION 3.25)
project(kart_mpc VERSION 0.1.0 LANGUAGES CXX)

# A research framework for learning-based NMPC of a racing go-kart (see README.md).
# One library per folder; dependencies point down only:
#   experiments -> {sim, render, controller} -> models -> tracks -> common

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KART_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KART_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)
option(KART_BUILD_CLI "Build the kart command line (experiments/)" ON)
option(KART_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(KART_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang: the fuzz preset)" OFF)

# Eigen evaluates fixed-size products of at least this many rows or columns through its
# runtime-sized GEMV/GEMM kernels (default 8). The OCP's are 9 x 9 (states), and every
# 9 x 9 times 9 x 1 product went through a call to general_matrix_vector_product (perf of an
# RTI step); at 16 they are inlined coefficient loops. One value for every target (it
# selects template code, so it must agree across translation units).
add_compile_definitions(EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD=16)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(KartDependencies)
include(KartNativeArch)
include(KartTargets)

add_subdirectory(common)
add_subdirectory(tracks)
add_subdirectory(models)
add_subdirectory(controller)
if(KART_HAVE_BULLET)
  add_subdirectory(sim)
endif()
if(KART_HAVE_OSMESA)
  add_subdirectory(render)
endif()

if(KART_BUILD_CLI)
  add_subdirectory(experiments)
endif()

if(KART_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(KART_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

message(STATUS "kart: tests=${KART_BUILD_TESTS} benchmarks=${KART_BUILD_BENCHMARKS} "
               "cli=${KART_BUILD_CLI} bullet=${KART_HAVE_BULLET} osmesa=${KART_HAVE_OSMESA} "
               "ros=${KART_HAVE_ROS}")
