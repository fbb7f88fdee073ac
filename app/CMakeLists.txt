file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
# The subcommands as a library, so tests can call them without a process.
add_library(qocsim_app STATIC ${app_sources})
target_include_directories(qocsim_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qocsim_app PUBLIC qocsim_api qocsim_viz qocsim_batch qocsim_studies CLI11::CLI11)

add_executable(qocsim main.cc)
target_link_libraries(qocsim PRIVATE qocsim_app)
install(TARGETS qocsim RUNTIME DESTINATION bin)

# The commit the build was configured from, for `qocsim --version`: two builds of one version
# tell themselves apart. Outputs record QOCSIM_VERSION only, so they stay byte-identical.
execute_process(COMMAND git describe --tags --always --dirty
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE QOCSIM_BUILD_ID OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE git_rc ERROR_QUIET)
if(NOT git_rc EQUAL 0 OR QOCSIM_BUILD_ID STREQUAL "")
  set(QOCSIM_BUILD_ID "not from a git checkout")
endif()
target_compile_definitions(qocsim PRIVATE QOCSIM_BUILD_ID="${QOCSIM_BUILD_ID}")
