# qocsim_add_module(name DEPS ... [PRIVATE_DEPS ...]): a static library qocsim_<name> from every
# .cc in <name>/, with the source root on the include path (#include "core/units.h").
# PRIVATE_DEPS are third-party libraries whose headers only the module's .cc files see.
function(qocsim_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${name}/*.cc)
  add_library(qocsim_${name} STATIC ${sources})
  target_include_directories(qocsim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(qocsim_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_definitions(qocsim_${name} PUBLIC QOCSIM_VERSION="${PROJECT_VERSION}")
endfunction()

# qocsim_add_test(module name LABEL quick|extensive): tests/<module>/<name>.cc, discovered by CTest.
function(qocsim_add_test module name)
  cmake_parse_arguments(ARG "" "LABEL" "DEPS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL quick)
  endif()
  add_executable(${name} ${PROJECT_SOURCE_DIR}/tests/${module}/${name}.cc)
  target_link_libraries(${name} PRIVATE qocsim_${module} ${ARG_DEPS} GTest::gtest_main)
  set(env "")
  if(QOCSIM_SANITIZE)
    set(env ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
    # Mesa's EGL leaks 112 B per context from JIT code LSan cannot attribute to a library.
    if(name STREQUAL "render_test" OR name STREQUAL "cli_test")
      set(env ENVIRONMENT "LSAN_OPTIONS=detect_leaks=0")
    endif()
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} ${env} DISCOVERY_TIMEOUT 60)
endfunction()
