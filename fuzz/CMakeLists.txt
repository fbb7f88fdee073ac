# libFuzzer targets (QOCSIM_FUZZ, clang only): scripts/fuzz builds and runs them.
foreach(target scene set histogram recording mesh trace)
  add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE qocsim_sim qocsim_render)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
