file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
# The subcommands as a library, so tests can call them without a process.
add_library(qocsim_app STATIC ${app_sources})
target_include_directories(qocsim_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qocsim_app PUBLIC qocsim_api qocsim_viz qocsim_batch qocsim_studies CLI11::CLI11)

add_executable(qocsim main.cc)
target_link_libraries(qocsim PRIVATE qocsim_app)
install(TARGETS qocsim RUNTIME DESTINATION bin)
