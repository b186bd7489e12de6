# The WASM module for the browser: embind bindings over mograph::Session (core/session.hpp).
# Built by the wasm preset (`emcmake cmake --preset wasm && cmake --build --preset wasm`);
# mograph.mjs + mograph.wasm land in web/wasm/ (git-ignored) next to the page.

# Core throws ParseError/InputError for bad files; the bindings catch them and hand the page a
# readable message, so exceptions must be catchable: native wasm exceptions (Chromium and Node
# 20 both run them; emscripten's cache has these libraries prebuilt).
set(MOGRAPH_WASM_EH -fwasm-exceptions)
# Bulk memory: clang turns memset/memcpy into memory.fill/memory.copy, which V8 runs natively;
# without it they are musl's loops, run by V8's baseline tier on the first build (memset was
# 10 ms of the walker's 40 ms there: zeroing new vectors). The -pthread module has it already.
set(MOGRAPH_WASM_BULK -mbulk-memory)
target_compile_options(mograph_core PRIVATE ${MOGRAPH_WASM_EH} ${MOGRAPH_WASM_BULK})

# Binaryen inlines every function that has one caller, however large, undoing the core's
# noinline marks: the graph build's stages became one 28 KB function (the walker generator 19 KB)
# whose loops spent V8's tier-up budget, so V8 optimized each in the background (~100 ms of CPU
# apiece here, more in Chromium) while the first build and training ran, for code that runs once.
# Large one-caller functions stay functions; LLVM has already inlined what is hot.
set(MOGRAPH_WASM_INLINING "-sBINARYEN_EXTRA_PASSES=--one-caller-inline-max-function-size=200")

# emmalloc instead of dlmalloc: dlmalloc's malloc is one 5.9 KB function that got hot enough
# during the walker's first build for V8 to optimize it in the background (20 ms of a core, here
# while the first training ran, beside run_episode's own optimization); emmalloc's are small.
# Warm builds (tests/js/bench-wasm.mjs: walker, CMU 16), and CMU 16's first load and build
# together, take the same time with either in Node.
set(MOGRAPH_WASM_MALLOC -sMALLOC=emmalloc)

add_executable(mograph_wasm bindings.cpp)
target_link_libraries(mograph_wasm PRIVATE mograph_core)
target_compile_options(mograph_wasm PRIVATE ${MOGRAPH_WASM_EH} ${MOGRAPH_WASM_BULK} -Wall -Wextra)
target_link_options(mograph_wasm PRIVATE ${MOGRAPH_WASM_EH} ${MOGRAPH_WASM_BULK} --bind -O3 ${MOGRAPH_WASM_INLINING}
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createMograph
  -sENVIRONMENT=web,worker,node -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB
  -sINITIAL_MEMORY=64MB ${MOGRAPH_WASM_MALLOC})
set_target_properties(mograph_wasm PROPERTIES OUTPUT_NAME mograph SUFFIX ".mjs")
add_custom_command(TARGET mograph_wasm POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_SOURCE_DIR}/web/wasm
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE_DIR:mograph_wasm>/mograph.mjs
          $<TARGET_FILE_DIR:mograph_wasm>/mograph.wasm ${CMAKE_SOURCE_DIR}/web/wasm/
  COMMENT "web/wasm/mograph.{mjs,wasm}")

# The threaded module (web/wasm/mograph-mt.{mjs,wasm,worker.js}): the same bindings over a core
# built with -pthread (every object of a threaded link needs it, so the core is built twice). The
# grid spreads its tiles over min(8, navigator.hardwareConcurrency) workers, pre-started in a pool so
# that blocking joins work; the page must be cross-origin isolated (COOP/COEP) to run it.
option(MOGRAPH_WASM_THREADS "also build the -pthread module mograph-mt" ON)
# Wasm exceptions here too. With -pthread, Emscripten 3.1.6's libunwind declares the landing-pad
# context (__wasm_lpad_context) thread_local, while clang 14's landing pads write it as a plain
# global: the personality routine then reads an empty context, and a throw reaches only
# catch (...) ("unknown error" for every error). So the module links its own build of that one
# file (the toolchain's Unwind-wasm.c) with thread_local defined away, which matches the
# compiler. Only the calling thread makes typed catches (the session's parsing); the pool's tasks
# catch (...) only (grid_engine.cpp), which reads no context, so one context is enough. With
# JavaScript exceptions instead, every call that may throw past a destructor went out to
# JavaScript and back: the walker's first build and training in a bare Chromium worker took
# 39.3 ms against 35.1 ms now (medians of six interleaved runs).
set(MOGRAPH_WASM_MT_EH -fwasm-exceptions)
if(MOGRAPH_WASM_THREADS)
  set(MOGRAPH_UNWIND_WASM ${EMSCRIPTEN_ROOT_PATH}/system/lib/libunwind/src/Unwind-wasm.c)
  if(NOT EXISTS ${MOGRAPH_UNWIND_WASM})
    message(FATAL_ERROR "the threaded module needs Emscripten's ${MOGRAPH_UNWIND_WASM} (see the comment above it)")
  endif()
  add_library(mograph_unwind_mt OBJECT ${MOGRAPH_UNWIND_WASM})
  target_include_directories(mograph_unwind_mt PRIVATE ${EMSCRIPTEN_ROOT_PATH}/system/lib/libunwind/include)
  # the flags Emscripten builds libunwind-mt-except with (tools/system_libs.py), and no thread_local
  target_compile_options(mograph_unwind_mt PRIVATE -pthread -fwasm-exceptions -Oz -D_Thread_local=)
  target_compile_definitions(mograph_unwind_mt PRIVATE NDEBUG __USING_WASM_EXCEPTIONS__
    _LIBUNWIND_DISABLE_VISIBILITY_ANNOTATIONS)
  add_library(mograph_core_mt STATIC ${MOGRAPH_CORE_SOURCES})
  target_include_directories(mograph_core_mt PUBLIC ${CMAKE_SOURCE_DIR}/core/include)
  target_include_directories(mograph_core_mt SYSTEM PRIVATE /usr/include/stb)
  target_link_libraries(mograph_core_mt PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE FastFloat::fast_float)
  target_compile_definitions(mograph_core_mt PUBLIC EIGEN_MPL2_ONLY)
  if(MOGRAPH_HAVE_GLTF)  # the same optional readers as mograph_core (top-level CMakeLists)
    target_include_directories(mograph_core_mt SYSTEM PRIVATE ${CMAKE_BINARY_DIR}/tinygltf-include)
    target_compile_definitions(mograph_core_mt PUBLIC MOGRAPH_HAVE_GLTF)
  endif()
  target_compile_options(mograph_core_mt PRIVATE -Wall -Wextra ${MOGRAPH_WASM_MT_EH} -pthread)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/core/src/grid_kernel_wasm.cpp
    PROPERTIES COMPILE_OPTIONS "${MOGRAPH_KERNEL_FLAGS}")
  set(MOGRAPH_POOL "typeof navigator!='undefined'&&navigator.hardwareConcurrency?Math.min(8,navigator.hardwareConcurrency):typeof require=='function'?Math.min(8,require('os').cpus().length):4")
  add_executable(mograph_wasm_mt bindings.cpp $<TARGET_OBJECTS:mograph_unwind_mt>)
  target_link_libraries(mograph_wasm_mt PRIVATE mograph_core_mt)
  target_compile_options(mograph_wasm_mt PRIVATE ${MOGRAPH_WASM_MT_EH} -Wall -Wextra -pthread)
  target_link_options(mograph_wasm_mt PRIVATE ${MOGRAPH_WASM_MT_EH} --bind -O3 ${MOGRAPH_WASM_INLINING} -pthread
    "-sPTHREAD_POOL_SIZE=${MOGRAPH_POOL}"
    -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createMograph
    -sENVIRONMENT=web,worker,node -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=2GB
    -sINITIAL_MEMORY=64MB ${MOGRAPH_WASM_MALLOC})
  set_target_properties(mograph_wasm_mt PROPERTIES OUTPUT_NAME mograph-mt SUFFIX ".mjs")
  # The pool's worker script is CommonJS; the repository's package.json says "type": "module", so
  # node needs this beside it to load the workers (browsers load it as a classic worker anyway).
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/package.json "{ \"type\": \"commonjs\" }\n")
  add_custom_command(TARGET mograph_wasm_mt POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_SOURCE_DIR}/web/wasm
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE_DIR:mograph_wasm_mt>/mograph-mt.mjs
            $<TARGET_FILE_DIR:mograph_wasm_mt>/mograph-mt.wasm
            $<TARGET_FILE_DIR:mograph_wasm_mt>/mograph-mt.worker.js ${CMAKE_CURRENT_BINARY_DIR}/package.json
            ${CMAKE_SOURCE_DIR}/web/wasm/
    COMMENT "web/wasm/mograph-mt.{mjs,wasm,worker.js}")
endif()
