# libFuzzer targets: one program per fuzz/fuzz_*.cpp. Configure with the `fuzz` preset (clang).
# The core is instrumented too (fuzzer-no-link) so coverage guides the fuzzer into the parsers.
target_compile_options(mograph_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
file(GLOB MOGRAPH_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/fuzz/fuzz_*.cpp)
foreach(src ${MOGRAPH_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mograph_core)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
