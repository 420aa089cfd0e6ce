# Fuzzing the config loader (issue 7). config_fuzz.cpp is the harness (LLVMFuzzerTestOneInput);
# corpus/ its seed corpus, replayed by ctest with any compiler; tools/fuzz runs libFuzzer.

# fuzz_config_replay: the harness driven by a plain main() over the corpus files.
add_executable(fuzz_config_replay config_fuzz.cpp replay_main.cpp)
target_link_libraries(fuzz_config_replay PRIVATE wtsim_sim)
target_compile_definitions(fuzz_config_replay PRIVATE WTSIM_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
add_test(NAME fuzz_config_corpus_replay
         COMMAND fuzz_config_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_config_corpus_replay PROPERTIES TIMEOUT 300)

# config_fuzz: the libFuzzer target, with clang only. The config sources are compiled into it
# again, with coverage instrumentation (-fsanitize=fuzzer) and ASan/UBSan, so that libFuzzer sees
# the loader's branches whatever WTSIM_SANITIZE the rest of the tree has. yaml-cpp is the
# system's library and not instrumented: the fuzzer sees no coverage inside it (yaml.dict helps).
option(WTSIM_FUZZ "Build the libFuzzer target config_fuzz (clang only)" OFF)
if(WTSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "WTSIM_FUZZ=ON needs clang (libFuzzer); configure with CXX=clang++ (see tools/fuzz)")
  endif()
  file(GLOB WTSIM_FUZZ_CONFIG_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/config/*.cpp)
  add_executable(config_fuzz config_fuzz.cpp ${WTSIM_FUZZ_CONFIG_SOURCES})
  target_link_libraries(config_fuzz PRIVATE wtsim_models wtsim_controllers wtsim_io yaml-cpp Eigen3::Eigen)
  target_compile_definitions(config_fuzz PRIVATE WTSIM_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  set(WTSIM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(config_fuzz PRIVATE ${WTSIM_FUZZ_FLAGS} -g)
  target_link_options(config_fuzz PRIVATE ${WTSIM_FUZZ_FLAGS})
  set_target_properties(config_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  # The same corpus through libFuzzer itself (-runs=0: run each input once, no mutation).
  add_test(NAME fuzz_config_corpus_libfuzzer
           COMMAND config_fuzz -runs=0 -rss_limit_mb=2048 -timeout=10 ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  set_tests_properties(fuzz_config_corpus_libfuzzer PROPERTIES TIMEOUT 600)
endif()
