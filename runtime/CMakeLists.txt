cmake_minimum_required(VERSION 3.18)
project(specpoly LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -ffast-math stays off: the solver's tolerances assume IEEE semantics.
option(SPECPOLY_FAST_MATH "Compile with -ffast-math (not recommended)" OFF)
option(SPECPOLY_NATIVE "Tune for the build machine (-march=native)" OFF)

set(SPECPOLY_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(SPECPOLY_WARNINGS -Wall -Wextra -Wpedantic -Werror)
# errno from sqrt is never read; without it sqrt inlines to one instruction (IEEE semantics stay).
add_compile_options(-fno-math-errno)

add_library(specpoly_runtime STATIC
  src/chain_table.cpp
  src/solver.cpp
  src/query_check.cpp
  src/validate.cpp
  src/reduced_resultant.cpp
  src/bench.cpp
  src/bisection.cpp
  src/seed_roots.cpp
  src/forward_trace.cpp
  src/bezout_lanes.cpp
  src/seed_lanes.cpp
  src/det_scan.cpp
  src/batch_solver.cpp
  src/batch_bench.cpp
  src/fma_peak.cpp
  src/batch/lane_stages.cpp
  src/batch/stages_scalar.cpp
  src/batch/stages_avx2.cpp
  src/batch/stages_avx512.cpp
  src/render/cone_tree.cpp
  src/render/embree_scene.cpp
  src/render/path_measure.cpp
  src/render/path_search.cpp
  src/render/caustics.cpp
  src/render/glints.cpp
  src/render/renderer.cpp
  src/render/photon_reference.cpp
  src/render/obj_loader.cpp)
target_include_directories(specpoly_runtime PUBLIC include ${SPECPOLY_ROOT}/generated)
target_include_directories(specpoly_runtime PRIVATE src)
# The batched stages are compiled once per instruction set, each file with its own flags, and
# chosen at run time (batch/lane_stages.cpp); the rest of the library stays baseline x86-64.
# No contraction into FMA: lane for lane, the kernels then round exactly as the scalar path
# (built without FMA) does, so batched and scalar answers differ only through the root stage.
set_source_files_properties(src/batch/stages_avx2.cpp PROPERTIES
                            COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
# GCC 12 reports the deliberately undefined registers of its own avx512fintrin.h
# (_mm512_undefined_*) as uninitialised once inlined; only that file gets the two warnings off.
set_source_files_properties(src/batch/stages_avx512.cpp PROPERTIES
                            COMPILE_OPTIONS
                            "-mavx512f;-mavx2;-mfma;-ffp-contract=off;-Wno-uninitialized;-Wno-maybe-uninitialized")
# The seed polish must round lane for lane as the scalar newton_polish (built without FMA). Its
# helpers pass 64-byte vectors by value: GCC's note that this ABI differs without AVX-512 does not
# concern functions with internal linkage, which flatten inlines into each clone.
set_source_files_properties(src/seed_lanes.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
# The FMA peak probe must contract a * m + c into one instruction (its own targets name FMA).
set_source_files_properties(src/fma_peak.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader REQUIRED)
# xsimd is header-only; its CMake package drags in an xtl link target Debian does not ship.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
target_include_directories(specpoly_runtime PUBLIC ${XSIMD_INCLUDE_DIR})
target_link_libraries(specpoly_runtime PUBLIC Eigen3::Eigen embree TBB::tbb tinyobjloader::tinyobjloader)
target_compile_options(specpoly_runtime PRIVATE ${SPECPOLY_WARNINGS})
if(SPECPOLY_FAST_MATH)
  target_compile_options(specpoly_runtime PUBLIC -ffast-math)
endif()
if(SPECPOLY_NATIVE)
  target_compile_options(specpoly_runtime PUBLIC -march=native)
endif()

find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_specpoly python/module.cpp python/bind_render.cpp python/bind_mesh_io.cpp)
target_link_libraries(_specpoly PRIVATE specpoly_runtime)
target_compile_options(_specpoly PRIVATE -Wall -Wextra)
# The extension lands inside the Python package so the installed CLI imports it directly.
set_target_properties(_specpoly PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                      ${SPECPOLY_ROOT}/generator/specpoly)

enable_testing()
find_package(GTest REQUIRED)
file(GLOB SPECPOLY_CPP_TESTS CONFIGURE_DEPENDS ${SPECPOLY_ROOT}/tests/cpp/test_*.cpp)
foreach(test_source ${SPECPOLY_CPP_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE specpoly_runtime GTest::gtest_main)
  target_compile_options(${test_name} PRIVATE ${SPECPOLY_WARNINGS})
  # White-box tests reach the runtime's internal headers (the per-architecture stage tables).
  target_include_directories(${test_name} PRIVATE src)
  add_test(NAME ${test_name} COMMAND ${test_name})
endforeach()
