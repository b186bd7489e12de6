# The WASM module for the browser: embind bindings over mograph::Session (core/session.hpp).
# Built by the wasm preset (`emcmake cmake --preset wasm && cmake --build --preset wasm`);
# mograph.mjs + mograph.wasm land in web/wasm/ (git-ignored) next to the page.

# Core throws ParseError/InputError for bad files; the bindings catch them and hand the page a
# readable message, so exceptions must be catchable: native wasm exceptions (Chromium and Node
# 20 both run them; emscripten's cache has these libraries prebuilt).
set(MOGRAPH_WASM_EH -fwasm-exceptions)
target_compile_options(mograph_core PRIVATE ${MOGRAPH_WASM_EH})

add_executable(mograph_wasm bindings.cpp)
target_link_libraries(mograph_wasm PRIVATE mograph_core)
target_compile_options(mograph_wasm PRIVATE ${MOGRAPH_WASM_EH} -Wall -Wextra)
target_link_options(mograph_wasm PRIVATE ${MOGRAPH_WASM_EH} --bind -O3
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createMograph
  -sENVIRONMENT=web,worker,node -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB
  -sINITIAL_MEMORY=64MB)
set_target_properties(mograph_wasm PROPERTIES OUTPUT_NAME mograph SUFFIX ".mjs")
add_custom_command(TARGET mograph_wasm POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_SOURCE_DIR}/web/wasm
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE_DIR:mograph_wasm>/mograph.mjs
          $<TARGET_FILE_DIR:mograph_wasm>/mograph.wasm ${CMAKE_SOURCE_DIR}/web/wasm/
  COMMENT "web/wasm/mograph.{mjs,wasm}")
