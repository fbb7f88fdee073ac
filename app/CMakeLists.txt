file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
# The subcommands as a library, so tests can call them without a process.
add_library(qocsim_app STATIC ${app_sources})
target_include_directories(qocsim_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qocsim_app PUBLIC qocsim_api qocsim_viz qocsim_batch qocsim_studies CLI11::CLI11)

add_executable(qocsim main.cc)
target_link_libraries(qocsim PRIVATE qocsim_app)
install(TARGETS qocsim RUNTIME DESTINATION bin)

# The commit the sources are at when built, for `qocsim --version`: two builds of one version
# tell themselves apart. Every build looks (a few ms); the header changes, and main.cc with it,
# only when the commit does. Outputs record QOCSIM_VERSION only, so they stay byte-identical.
set(build_id_header ${CMAKE_CURRENT_BINARY_DIR}/generated/build_id.h)
add_custom_target(qocsim_build_id
                  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${build_id_header}
                          -P ${PROJECT_SOURCE_DIR}/cmake/BuildId.cmake
                  BYPRODUCTS ${build_id_header} VERBATIM)
add_dependencies(qocsim qocsim_build_id)
target_include_directories(qocsim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Shell completion and the man page, generated from the built binary (its commands, flags and
# scene keys), so neither can fall behind them. The man page needs help2man (scripts/setup).
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/qocsim.bash
                   COMMAND qocsim completion bash > ${CMAKE_CURRENT_BINARY_DIR}/qocsim.bash
                   DEPENDS qocsim VERBATIM)
set(qocsim_docs ${CMAKE_CURRENT_BINARY_DIR}/qocsim.bash)
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/qocsim.1
                     COMMAND ${PROJECT_SOURCE_DIR}/cmake/man_page.sh $<TARGET_FILE:qocsim>
                             ${CMAKE_CURRENT_BINARY_DIR}/qocsim.1
                     DEPENDS qocsim ${PROJECT_SOURCE_DIR}/cmake/man_page.sh VERBATIM)
  list(APPEND qocsim_docs ${CMAKE_CURRENT_BINARY_DIR}/qocsim.1)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/qocsim.1 DESTINATION share/man/man1)
endif()
add_custom_target(qocsim_shell_docs ALL DEPENDS ${qocsim_docs})
add_dependencies(qocsim_shell_docs qocsim)  # run only once the binary is linked
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/qocsim.bash DESTINATION share/bash-completion/completions
        RENAME qocsim)
