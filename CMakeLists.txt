cmake_minimum_required(VERSION 3.22)
project(qocsim VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QOCSIM_WERROR "Treat warnings as errors" OFF)
option(QOCSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QOCSIM_TSAN "Build with ThreadSanitizer (scripts/test --tsan)" OFF)
option(QOCSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(QOCSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(QOCSIM_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz)" OFF)
option(QOCSIM_PYTHON "Build the Python module (python/) when python3-dev, pybind11 and numpy are found" ON)
if(QOCSIM_SANITIZE OR QOCSIM_FUZZ)
  set(QOCSIM_PYTHON OFF)  # an instrumented extension needs the runtime preloaded into python3
endif()
if(QOCSIM_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the module links the static module libraries
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Sanitizers)
if(QOCSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QOCSIM_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  # Everything instrumented for coverage, ASan and UBSan; the targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
include(QocsimModule)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# OSMesa is the fallback GL back-end, loaded on first use (render/gl_context.cc): linked, it
# maps Mesa's LLVM into every command and costs 27 ms of each process start. Its headers are
# used at build time, its library by soname (the development symlink's target) at run time.
find_library(QOCSIM_OSMESA_LIBRARY NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
set(QOCSIM_OSMESA_SONAME ${QOCSIM_OSMESA_LIBRARY})
if(IS_SYMLINK ${QOCSIM_OSMESA_LIBRARY})
  file(READ_SYMLINK ${QOCSIM_OSMESA_LIBRARY} QOCSIM_OSMESA_SONAME)
endif()
get_filename_component(QOCSIM_OSMESA_SONAME ${QOCSIM_OSMESA_SONAME} NAME)
add_library(qocsim_osmesa_headers INTERFACE)
target_include_directories(qocsim_osmesa_headers INTERFACE ${OSMESA_INCLUDE_DIRS})
target_compile_definitions(qocsim_osmesa_headers INTERFACE
                           QOCSIM_OSMESA_SONAME="${QOCSIM_OSMESA_SONAME}")
target_link_libraries(qocsim_osmesa_headers INTERFACE ${CMAKE_DL_LIBS})
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
find_package(Eigen3 REQUIRED NO_MODULE)

if(QOCSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# One call per module; DEPS are the modules (and libraries) it may use.
qocsim_add_module(core    DEPS fmt::fmt Threads::Threads Boost::headers nlohmann_json::nlohmann_json)
qocsim_add_module(network DEPS qocsim_core)
qocsim_add_module(control DEPS qocsim_network nlohmann_json::nlohmann_json PRIVATE_DEPS Eigen3::Eigen)
qocsim_add_module(scheduler DEPS qocsim_control PRIVATE_DEPS PkgConfig::CBC)
qocsim_add_module(physics DEPS qocsim_core PRIVATE_DEPS PkgConfig::BULLET)
qocsim_add_module(agv     DEPS qocsim_physics)
qocsim_add_module(sim     DEPS qocsim_scheduler qocsim_agv PRIVATE_DEPS PkgConfig::YAMLCPP)
qocsim_add_module(render  DEPS qocsim_core Eigen3::Eigen
                  PRIVATE_DEPS nlohmann_json::nlohmann_json qocsim_osmesa_headers PkgConfig::EGL
                               PkgConfig::FREETYPE
                               PkgConfig::ASSIMP PkgConfig::LIBPNG)

# The top floors, one way: app, python -> viz, api -> studies, batch -> sim.
qocsim_add_module(studies DEPS qocsim_sim)
qocsim_add_module(batch   DEPS qocsim_sim Boost::headers PRIVATE_DEPS PkgConfig::YAMLCPP)
qocsim_add_module(viz     DEPS qocsim_batch qocsim_studies qocsim_render
                          nlohmann_json::nlohmann_json)
qocsim_add_module(api     DEPS qocsim_studies qocsim_batch qocsim_sim)

add_subdirectory(app)
if(QOCSIM_PYTHON)
  add_subdirectory(python)
endif()
if(QOCSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(QOCSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(QOCSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
