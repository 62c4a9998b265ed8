cmake_minimum_required(VERSION 3.22)
project(hamilton VERSION 0.1.0 LANGUAGES CXX)

# Hamilton: an offscreen renderer for 3D slices of 4D quaternion Julia sets.
# One static library per src/ folder, the `hamilton` command, GoogleTest tests
# under tests/ (mirroring src/), benchmarks under tools/bench/. docs/DESIGN.md
# describes the architecture. The libraries and what each links (arrows point from
# a library to what it uses; nothing points upward; each external library is linked
# by the library whose sources include it, PUBLIC where its headers do):
#
#   util     -> TBB, Threads            TBB door, atomic files, errors, frame lists,
#                                       progress, memory, number formatting, processes,
#                                       stop requests, hashes
#   core     -> util, toml++            quaternions, rotations, interpolation,
#                                       animation, the scene model and loader
#   fractal  -> core, OpenVDB           Julia kernels, the tiled volume builder, VDB I/O
#   render   -> fractal, image,         camera, accelerator, marcher, shading, denoiser,
#               Embree, Imath           renderer, framebuffer, EXR layout (written by image)
#   image    -> util, OpenEXR, libdl    image I/O, frame files and encodings, comparison,
#                                       reports, sequences, contact sheets, movies
#                                       (no OpenVDB, no Embree); every OIIO call is in
#                                       the module libhamilton_oiio.so, opened on first use
#   batch    -> render, image           the batch driver: frames, volume cache, resume
#   farm     -> batch                   Slurm scripts, sinfo/squeue, submission, status
#   mesh     -> fractal                 polygon meshes of the level set, PLY/OBJ/STL files
#   tools/hamilton                      argument parsing and printing only: the front
#            -> core, CLI11             `hamilton` and
#            -> farm, image, mesh       `hamilton-engine`
#
# Sources are collected per folder with CONFIGURE_DEPENDS globs, so adding a file
# to a folder needs no edit here: every tests/**/NAME_test.cpp becomes one test
# program (linked to the library of its folder), every tests/**/NAME_test.sh one
# shell test, every tools/bench/NAME.cpp one benchmark program.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HAMILTON_BUILD_TESTS "Build the test suite" ON)
option(HAMILTON_BUILD_BENCHMARKS "Build the benchmarks under tools/bench" ON)

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Imath REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(CLI11 REQUIRED)  # tools/hamilton/arguments.h includes <CLI/CLI.hpp>

# OpenVDB installs no package configuration, only its own FindOpenVDB.cmake, under
# <prefix>/lib[/<multiarch>|64]/cmake/OpenVDB (Debian: lib/x86_64-linux-gnu). Look
# for it under every prefix CMake searches (CMAKE_PREFIX_PATH, the system ones), or
# take OpenVDB_MODULE_DIR from the command line. The folder is on CMAKE_MODULE_PATH
# only for this call: it also holds a FindTBB.cmake and a FindOpenEXR.cmake, which
# would otherwise win over the packages' own configurations found above.
find_path(OpenVDB_MODULE_DIR FindOpenVDB.cmake
  PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB lib64/cmake/OpenVDB
    lib/cmake/OpenVDB share/OpenVDB/cmake
  DOC "Folder holding OpenVDB's FindOpenVDB.cmake")
if(NOT OpenVDB_MODULE_DIR)
  message(FATAL_ERROR "FindOpenVDB.cmake not found (Debian: libopenvdb-dev); "
    "pass -DOpenVDB_MODULE_DIR=<folder holding it>")
endif()
set(_hamilton_module_path ${CMAKE_MODULE_PATH})
list(APPEND CMAKE_MODULE_PATH ${OpenVDB_MODULE_DIR})
find_package(OpenVDB REQUIRED)
set(CMAKE_MODULE_PATH ${_hamilton_module_path})

# Debian's OpenImageIO target lists /usr/include/opencv4, which does not exist
# unless OpenCV is installed; CMake then refuses the target. Filter it out.
foreach(_oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${_oiio_target})
    foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
      get_target_property(_dirs ${_oiio_target} ${_prop})
      if(_dirs)
        list(FILTER _dirs EXCLUDE REGEX "opencv4")
        set_target_properties(${_oiio_target} PROPERTIES ${_prop} "${_dirs}")
      endif()
    endforeach()
  endif()
endforeach()

# Warnings: on, and kept clean. CI (tools/setup.sh test) builds with HAMILTON_WERROR=ON,
# with GCC and with clang, so that a new warning fails it. Clang has no -Wshadow=local
# (its -Wshadow also flags locals that shadow fields and globals): GCC's build holds that one.
option(HAMILTON_WERROR "Treat compiler warnings as errors" OFF)
add_library(hamilton_warnings INTERFACE)
target_compile_options(hamilton_warnings INTERFACE
  -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor
  -Wno-deprecated-declarations $<$<BOOL:${HAMILTON_WERROR}>:-Werror>)

# Generated version header.
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/hamilton/version.h @ONLY)

function(hamilton_library name folder)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${folder}/*.cpp)
  if(NOT _sources)  # a layer that is all headers so far still links as a library
    set(_sources ${CMAKE_BINARY_DIR}/generated/${name}_empty.cpp)
    file(WRITE ${_sources} "// ${name} has no .cpp files yet\n")
  endif()
  add_library(${name} STATIC ${_sources})
  add_library(hamilton::${folder} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(${name} PRIVATE hamilton_warnings)
endfunction()

hamilton_library(hamilton_util util)
target_link_libraries(hamilton_util PUBLIC TBB::tbb Threads::Threads)

hamilton_library(hamilton_core core)
target_link_libraries(hamilton_core PUBLIC hamilton_util PRIVATE tomlplusplus::tomlplusplus)

hamilton_library(hamilton_fractal fractal)
target_link_libraries(hamilton_fractal PUBLIC hamilton_core OpenVDB::openvdb)
# The batched Julia kernel vectorises only without sqrt's errno path and FP traps.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/fractal/julia_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

hamilton_library(hamilton_render render)
target_link_libraries(hamilton_render PUBLIC hamilton_fractal hamilton_image
  PRIVATE embree Imath::Imath)
# The refinement's AVX-512 orbits must stay bitwise the scalar kernel's: no FMA may be
# formed from its separate multiplies and adds (GCC contracts vector expressions).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/direct.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")
# The brick march (brick_march_lanes.h) at 1 and 4 lanes and at 8 lanes with AVX2:
# every width must round as the one-lane march does, so no FMA may be formed in
# either file; the 8-lane one is compiled for AVX2 (called only where the CPU has it).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/brick_march.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/brick_march_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
# The denoiser's row loops hold float compares (max, the floor of its exp): GCC
# vectorises them only when it may assume no FP trap is observed. It changes no result
# (no FP exceptions are ever enabled); the loops are 3× faster.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/render/denoise.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-trapping-math")

hamilton_library(hamilton_image image)
target_link_libraries(hamilton_image PUBLIC hamilton_util PRIVATE OpenEXR::OpenEXR ${CMAKE_DL_LIBS})
# OpenImageIO lives in a module opened on first use (src/image/oiio_door.h): no
# Hamilton program links it, so none pays its ~240 libraries at start-up.
add_library(hamilton_oiio MODULE ${CMAKE_SOURCE_DIR}/src/image/oiio/module.cpp)
target_include_directories(hamilton_oiio PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hamilton_oiio PRIVATE OpenImageIO::OpenImageIO hamilton_warnings)
set_target_properties(hamilton_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/image/oiio_door.cpp PROPERTIES
  COMPILE_DEFINITIONS "HAMILTON_MODULE_DIR=\"${CMAKE_BINARY_DIR}\"")
add_dependencies(hamilton_image hamilton_oiio)

hamilton_library(hamilton_batch batch)
target_link_libraries(hamilton_batch PUBLIC hamilton_render hamilton_image hamilton_mesh)

hamilton_library(hamilton_farm farm)
target_link_libraries(hamilton_farm PUBLIC hamilton_batch)

hamilton_library(hamilton_mesh mesh)
target_link_libraries(hamilton_mesh PUBLIC hamilton_fractal)

# Everything, for the command, end-to-end tests and benchmarks.
add_library(hamilton_all INTERFACE)
target_link_libraries(hamilton_all INTERFACE hamilton_farm hamilton_image hamilton_mesh)

# The command is two programs (tools/hamilton/commands.h): `hamilton`, the front,
# links util and core only and answers --help, --version and check at once; it
# execs `hamilton-engine` (everything else) beside it for the other commands.
add_library(hamilton_command STATIC ${CMAKE_SOURCE_DIR}/tools/hamilton/arguments.cpp
  ${CMAKE_SOURCE_DIR}/tools/hamilton/commands.cpp ${CMAKE_SOURCE_DIR}/tools/hamilton/cmd_check.cpp)
target_link_libraries(hamilton_command PUBLIC hamilton_core CLI11::CLI11 PRIVATE hamilton_warnings)
file(GLOB _engine_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/hamilton/cmd_*.cpp)
list(REMOVE_ITEM _engine_sources ${CMAKE_SOURCE_DIR}/tools/hamilton/cmd_check.cpp)
add_executable(hamilton-engine ${CMAKE_SOURCE_DIR}/tools/hamilton/engine.cpp ${_engine_sources})
target_link_libraries(hamilton-engine PRIVATE hamilton_command hamilton_all hamilton_warnings)
add_executable(hamilton ${CMAKE_SOURCE_DIR}/tools/hamilton/main.cpp)
target_link_libraries(hamilton PRIVATE hamilton_command hamilton_warnings)
# Building `hamilton` builds the whole command: the front, the engine, the module.
add_dependencies(hamilton hamilton-engine hamilton_oiio)
set_target_properties(hamilton hamilton-engine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(HAMILTON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp)
  foreach(_test ${_tests})
    get_filename_component(_name ${_test} NAME_WE)
    file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR}/tests ${_test})
    get_filename_component(_dir ${_rel} DIRECTORY)
    set(_target ${_dir}_${_name})
    add_executable(${_target} ${_test})
    # A test links the library of the folder it mirrors, and so needs only what
    # that library needs (tests/image builds without OpenVDB and Embree).
    set(_library hamilton_${_dir})
    if(NOT TARGET ${_library} OR _dir STREQUAL "all")
      set(_library hamilton_all)
    endif()
    # Renderer tests also read images back (POV-Ray's, the golden EXRs).
    if(_dir STREQUAL "render")
      list(APPEND _library hamilton_image)
    endif()
    target_link_libraries(${_target} PRIVATE ${_library} hamilton_warnings GTest::gtest GTest::gtest_main)
    # A test that reads files back with OpenImageIO itself (an independent reader).
    file(STRINGS ${_test} _uses_oiio REGEX "include <OpenImageIO/")
    if(_uses_oiio)
      target_link_libraries(${_target} PRIVATE OpenImageIO::OpenImageIO)
    endif()
    # A test that makes half floats or Imath quaternions itself (no library of ours
    # hands Imath on).
    file(STRINGS ${_test} _uses_imath REGEX "include <Imath/")
    if(_uses_imath)
      target_link_libraries(${_target} PRIVATE Imath::Imath)
    endif()
    target_compile_definitions(${_target} PRIVATE
      HAMILTON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      HAMILTON_BINARY_DIR="${CMAKE_BINARY_DIR}"
      HAMILTON_EXECUTABLE="$<TARGET_FILE:hamilton>")
    # Only tests that run the command wait for it to be linked.
    file(STRINGS ${_test} _runs_command REGEX "HAMILTON_EXECUTABLE")
    if(_runs_command)
      add_dependencies(${_target} hamilton)
    endif()
    set_target_properties(${_target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    gtest_discover_tests(${_target} TEST_PREFIX "${_dir}/" DISCOVERY_TIMEOUT 60
      WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  endforeach()
  # The batched kernel built once per instruction set, without clones, for
  # tests/fractal/kernel_clones_test.sh: the AVX-512 and AVX2 clones must agree bitwise.
  foreach(_arch v3 v4)
    add_executable(kernel_clone_${_arch} ${CMAKE_SOURCE_DIR}/tests/fractal/kernel_clone_main.cpp
      ${CMAKE_SOURCE_DIR}/src/fractal/julia_batch.cpp)
    target_compile_definitions(kernel_clone_${_arch} PRIVATE HAMILTON_CLONES=)
    target_compile_options(kernel_clone_${_arch} PRIVATE -march=x86-64-${_arch})
    target_link_libraries(kernel_clone_${_arch} PRIVATE hamilton_core hamilton_warnings)
    set_target_properties(kernel_clone_${_arch} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_dependencies(hamilton kernel_clone_${_arch})
  endforeach()
  # Shell tests (end-to-end: the command line, Blender, Slurm). Each script gets
  # the hamilton binary, the source folder and the build folder as arguments.
  file(GLOB_RECURSE _shell_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.sh)
  foreach(_test ${_shell_tests})
    get_filename_component(_name ${_test} NAME_WE)
    file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR}/tests ${_test})
    get_filename_component(_dir ${_rel} DIRECTORY)
    add_test(NAME ${_dir}/${_name} COMMAND bash ${_test} $<TARGET_FILE:hamilton>
             ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
    # Exit code 77 means "a prerequisite is missing here"; reported as skipped.
    set_tests_properties(${_dir}/${_name} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()

if(HAMILTON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/bench/*.cpp)
  foreach(_bench ${_benches})
    get_filename_component(_name ${_bench} NAME_WE)
    add_executable(${_name} ${_bench})
    target_link_libraries(${_name} PRIVATE hamilton_all hamilton_warnings benchmark::benchmark)
    target_compile_definitions(${_name} PRIVATE HAMILTON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      HAMILTON_EXECUTABLE="$<TARGET_FILE:hamilton>")
    set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
endif()

# Fuzzing: libFuzzer targets under tools/fuzz, built by tools/fuzz/run.sh with
# clang, ASan and UBSan into build-fuzz (tests and benchmarks off there).
option(HAMILTON_FUZZ "Build the libFuzzer targets under tools/fuzz (clang only)" OFF)
if(HAMILTON_FUZZ)
  add_subdirectory(tools/fuzz)
endif()
