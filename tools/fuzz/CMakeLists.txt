# libFuzzer targets (HAMILTON_FUZZ=ON; tools/fuzz/run.sh configures build-fuzz).
# Every tools/fuzz/NAME_fuzz.cpp becomes the program fuzz/NAME_fuzz, linked to the
# library its "// fuzz-links: hamilton_X" line names (hamilton_all when none). run.sh puts
# -fsanitize=fuzzer-no-link,address,undefined in CMAKE_CXX_FLAGS, so the libraries
# carry libFuzzer's coverage instrumentation; the targets add libFuzzer's main.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HAMILTON_FUZZ needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++-14")
endif()

# toml++ as headers, compiled into the scene loader (core/scene.cpp, its only
# user), so that libFuzzer sees the parser's branches: Debian's libtomlplusplus.so
# is not instrumented. Two known toml++ 3.3 faults are left as they are in that
# library and in our Release builds, where they end in a proper parse error:
# - internal asserts off: it asserts on headers such as "[\n" or "[[[1]]]"
#   (upstream tomlplusplus#301; with NDEBUG, clang would make that an assume);
# - no UBSan "unreachable" check: non-ASCII text where whitespace may stand, "[ é]",
#   reaches a __builtin_unreachable in its Unicode tables (tomlplusplus#190, #295).
# tests/fuzz/scene/toml-* keep them replayed.
set_target_properties(tomlplusplus::tomlplusplus PROPERTIES INTERFACE_COMPILE_OPTIONS "")
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/scene.cpp TARGET_DIRECTORY hamilton_core
  PROPERTIES COMPILE_OPTIONS "-DTOML_HEADER_ONLY=1;-DTOML_ASSERT(expr)=((void)0);-fno-sanitize=unreachable")

file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(_fuzzer ${_fuzzers})
  get_filename_component(_name ${_fuzzer} NAME_WE)
  file(STRINGS ${_fuzzer} _links REGEX "^// fuzz-links: " LIMIT_COUNT 1)
  string(REGEX REPLACE "^// fuzz-links: *" "" _library "${_links}")
  if(NOT _library)
    set(_library hamilton_all)
  endif()
  add_executable(${_name} ${_fuzzer})
  target_link_libraries(${_name} PRIVATE ${_library} hamilton_warnings)
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
