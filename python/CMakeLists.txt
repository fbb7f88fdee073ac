# The Python module: python/qocsim/ (the package) around the extension qocsim._qocsim.
# The interpreter is the system's (Debian's /usr/bin/python3 has python3-numpy), not the first
# python3 on PATH (a pyenv or venv shim without numpy); -DPython_EXECUTABLE=... chooses another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy)
if(Python_FOUND AND Python_NumPy_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "qocsim: no Python module (needs python3-dev, python3-numpy, pybind11-dev)")
  return()
endif()
message(STATUS "qocsim: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")

# The package in the build tree: PYTHONPATH=build/python.
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/qocsim)
pybind11_add_module(qocsim_python MODULE NO_EXTRAS module.cc kwargs.cc)  # no LTO: a quick link
set_target_properties(qocsim_python PROPERTIES OUTPUT_NAME _qocsim
                                               LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(qocsim_python PRIVATE qocsim_api)
# The drawing functions, in a module of their own: `import qocsim` does not load GL, fonts,
# meshes or video; qocsim.render and qocsim.compare import it on their first call.
pybind11_add_module(qocsim_python_render MODULE NO_EXTRAS render_module.cc kwargs.cc)
set_target_properties(qocsim_python_render PROPERTIES OUTPUT_NAME _render
                                                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(qocsim_python_render PRIVATE qocsim_viz)
add_dependencies(qocsim_python qocsim_python_render)  # one target builds the whole package
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/qocsim/*.py)
list(APPEND package_sources ${CMAKE_CURRENT_SOURCE_DIR}/qocsim/py.typed)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${package_dir}/${name} COPYONLY)
endforeach()
# The type stubs, generated from the built module's field lists (an instrumented module cannot
# be imported without its runtime preloaded, so a ThreadSanitizer build has none).
if(NOT QOCSIM_TSAN)
  add_custom_command(TARGET qocsim_python POST_BUILD
                     COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py
                             ${CMAKE_CURRENT_BINARY_DIR}
                     COMMENT "qocsim: Python type stubs (qocsim/__init__.pyi)")
  install(FILES ${package_dir}/__init__.pyi DESTINATION ${QOCSIM_PYTHON_INSTALL_DIR}/qocsim)
endif()

# Installed under the prefix, not where the interpreter's sysconfig points (Debian's points to
# /usr/local/lib/python3/dist-packages whatever the prefix): PYTHONPATH=<prefix>/<this>.
set(QOCSIM_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
    CACHE STRING "Where cmake --install puts the qocsim package, relative to the prefix")
install(TARGETS qocsim_python qocsim_python_render LIBRARY DESTINATION ${QOCSIM_PYTHON_INSTALL_DIR}/qocsim)
install(FILES ${package_sources} DESTINATION ${QOCSIM_PYTHON_INSTALL_DIR}/qocsim)

if(QOCSIM_BUILD_TESTS)
  set(python_env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR} QOCSIM_CLI=$<TARGET_FILE:qocsim>
                 QOCSIM_ASSETS=${PROJECT_SOURCE_DIR}/assets MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1)
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES LABELS quick ENVIRONMENT "${python_env}")
  # Installed into a prefix, the package imports from <prefix>/${QOCSIM_PYTHON_INSTALL_DIR}.
  set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install-test)
  add_test(NAME python_install
           COMMAND sh -c "rm -rf '${prefix}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' \
                          --prefix '${prefix}' >/dev/null && cd / && \
                          PYTHONPATH='${prefix}/${QOCSIM_PYTHON_INSTALL_DIR}' '${Python_EXECUTABLE}' \
                          -c 'import qocsim, sys; assert qocsim.__file__.startswith(sys.argv[1]); \
                          assert qocsim.tbs(prbs=10, mcs=5)[\"tbs\"] == 1160' '${prefix}'")
  set_tests_properties(python_install PROPERTIES LABELS quick)
  # pip install --no-build-isolation . (pyproject.toml, setup.py) into a prefix, from this build
  # directory (nothing is compiled again): it imports from there, with every argument in help().
  add_test(NAME python_pip_install
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/pip_install_check.py
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip-test)
  set_tests_properties(python_pip_install PROPERTIES LABELS quick DEPENDS python_install
                       ENVIRONMENT "PIP_ROOT_USER_ACTION=ignore;PIP_DISABLE_PIP_VERSION_CHECK=1")
  file(GLOB examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/python/*.py)
  foreach(example ${examples})
    get_filename_component(name ${example} NAME_WE)
    add_test(NAME python_example_${name}
             COMMAND ${Python_EXECUTABLE} ${example} --out ${CMAKE_CURRENT_BINARY_DIR}/examples)
    set_tests_properties(python_example_${name} PROPERTIES LABELS quick
                                                           ENVIRONMENT "${python_env}")
  endforeach()
endif()
