qocsim_add_test(core units_test)
qocsim_add_test(core random_test)
qocsim_add_test(core parallel_test)
qocsim_add_test(core atomic_file_test)
qocsim_add_test(core input_file_test)
qocsim_add_test(core resources_test)
qocsim_add_test(core journal_test)
qocsim_add_test(core columns_test)
qocsim_add_test(core geometry_test)
qocsim_add_test(core result_test)
qocsim_add_test(network delay_law_test)
qocsim_add_test(network measured_delay_test)
qocsim_add_test(network delay_sum_test)
target_compile_definitions(measured_delay_test PRIVATE QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
qocsim_add_test(network slot_grid_test)
qocsim_add_test(network tbs_test)
qocsim_add_test(network dimensioning_test)
qocsim_add_test(network link_loss_test)
qocsim_add_test(control consensus_test)
qocsim_add_test(control qoc_table_test)
qocsim_add_test(control moments_test)
target_link_libraries(moments_test PRIVATE Eigen3::Eigen)  # LargestModulus takes a matrix
qocsim_add_test(control timed_loop_test)
qocsim_add_test(control qoc_table_claims_test LABEL extensive)
qocsim_add_test(scheduler solvers_test)
# The same suite with 600 random instances against the MILP.
add_executable(solvers_property_test ${PROJECT_SOURCE_DIR}/tests/scheduler/solvers_test.cc)
target_compile_definitions(solvers_property_test PRIVATE QOCSIM_PROPERTY_INSTANCES=600)
target_link_libraries(solvers_property_test PRIVATE qocsim_scheduler GTest::gtest_main)
gtest_discover_tests(solvers_property_test TEST_FILTER "*Random*" TEST_PREFIX "property." PROPERTIES LABELS extensive)
qocsim_add_test(studies plan_evaluation_test)
qocsim_add_test(sim closed_loop_test)
qocsim_add_test(sim scene_test)
qocsim_add_test(studies paper_test)
qocsim_add_test(sim footprint_test)
qocsim_add_test(studies ablation_test)
qocsim_add_test(studies validity_test)
qocsim_add_test(batch sweep_test)
target_compile_definitions(sweep_test PRIVATE QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(scene_test PRIVATE QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
qocsim_add_test(agv fleet_test)
qocsim_add_test(agv drive_test)
qocsim_add_test(agv safety_test)
qocsim_add_test(render plot_test)
qocsim_add_test(render render_test)
qocsim_add_test(viz report_test)
target_compile_definitions(render_test PRIVATE QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
qocsim_add_test(app cli_test)
target_compile_definitions(cli_test PRIVATE QOCSIM_BINARY="$<TARGET_FILE:qocsim>"
                                           QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test qocsim qocsim_shell_docs)
# The catalogue of malformed inputs: one CTest entry (each process would otherwise list every
# command's flags again to build the catalogue); a failure names its case.
add_executable(malformed_inputs_test ${PROJECT_SOURCE_DIR}/tests/app/malformed_inputs_test.cc)
target_link_libraries(malformed_inputs_test PRIVATE qocsim_sim GTest::gtest_main)
target_compile_definitions(malformed_inputs_test PRIVATE QOCSIM_BINARY="$<TARGET_FILE:qocsim>")
add_dependencies(malformed_inputs_test qocsim)
add_test(NAME malformed_inputs COMMAND malformed_inputs_test)
set_tests_properties(malformed_inputs PROPERTIES LABELS quick)

# `qocsim schema` against an independent validator (python3-jsonschema): every shipped scene
# validates, wrong ones do not.
add_test(NAME scene_schema COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/sim/scene_schema.py
                                   $<TARGET_FILE:qocsim> ${PROJECT_SOURCE_DIR}/assets)
set_tests_properties(scene_schema PROPERTIES LABELS quick)

# A sweep as a job array on a real single-node Slurm, started and stopped by the script.
add_test(NAME slurm_sweep COMMAND ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_sweep_test.sh
                                  $<TARGET_FILE:qocsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_sweep PROPERTIES LABELS extensive TIMEOUT 1200)

# A short fuzz run of every libFuzzer target (scripts/fuzz: its own clang build in build-fuzz/).
add_test(NAME fuzz_smoke COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz 60)
set_tests_properties(fuzz_smoke PROPERTIES LABELS extensive TIMEOUT 3600)

# Mutation testing: hand-made mutants in turn on a scratch copy (scripts/mutate); fails if the
# quick suite lets a non-equivalent mutant survive.
add_test(NAME mutation_score COMMAND ${PROJECT_SOURCE_DIR}/scripts/mutate)
set_tests_properties(mutation_score PROPERTIES LABELS extensive TIMEOUT 7200)

# report.html in headless Chromium (installed by scripts/setup --browser).
add_executable(report_browser_test ${PROJECT_SOURCE_DIR}/tests/app/report_browser_test.cc)
target_link_libraries(report_browser_test PRIVATE qocsim_render GTest::gtest_main)
target_compile_definitions(report_browser_test PRIVATE QOCSIM_BINARY="$<TARGET_FILE:qocsim>"
                                                       QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(report_browser_test qocsim)
gtest_discover_tests(report_browser_test PROPERTIES LABELS extensive DISCOVERY_TIMEOUT 60)

# The benchmark suite against assets/benchmarks/reference.json: a scientific regression fails
# (exit 1); performance is reported in benchmark.md, not judged. The quick suite in every CI run.
add_test(NAME benchmark_quick
         COMMAND qocsim benchmark --suite quick
                 --suite-file ${PROJECT_SOURCE_DIR}/assets/benchmarks/suite.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/benchmark-quick)
set_tests_properties(benchmark_quick PROPERTIES LABELS quick TIMEOUT 1800)
add_test(NAME benchmark_full
         COMMAND qocsim benchmark --suite full
                 --suite-file ${PROJECT_SOURCE_DIR}/assets/benchmarks/suite.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/benchmark-full)
set_tests_properties(benchmark_full PROPERTIES LABELS extensive TIMEOUT 3600)

# The resource estimates against the peak RSS of the shipped scenes and commands (a minute).
qocsim_add_test(app resource_estimates_test LABEL extensive)
target_compile_definitions(resource_estimates_test PRIVATE QOCSIM_BINARY="$<TARGET_FILE:qocsim>"
                                                           QOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(resource_estimates_test qocsim)

# 1000 randomised commands with kills, concurrent pairs and user files: every output whole or
# absent, no user file lost (about a minute).
add_test(NAME output_soak COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/soak/output_soak.py
                                  $<TARGET_FILE:qocsim> 1000 1)
set_tests_properties(output_soak PROPERTIES LABELS extensive TIMEOUT 1800)

# The tyre model against the converged hinged model on every shipped wheeled scene, seeds 1-5:
# fleet AUC, settling time and Q_net within 5% (about 14 min on 2 cores).
add_test(NAME tyre_matrix COMMAND /usr/bin/python3
         ${PROJECT_SOURCE_DIR}/tests/physics_validation/tyre_matrix.py $<TARGET_FILE:qocsim>
         ${PROJECT_SOURCE_DIR}/assets)
set_tests_properties(tyre_matrix PROPERTIES LABELS extensive TIMEOUT 3600)

# The folders' include graph against the layering (scripts/check_layers).
add_test(NAME layering COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS quick)

# Every repository path the docs, README and comments name exists (scripts/check_docs_paths).
add_test(NAME docs_paths COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_docs_paths ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_paths PROPERTIES LABELS quick)

# clang-tidy's small clean set (.clang-tidy) on every source file (scripts/check_tidy).
add_test(NAME tidy COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_tidy ${CMAKE_BINARY_DIR})
set_tests_properties(tidy PROPERTIES LABELS quick TIMEOUT 900)

# The threaded suites under ThreadSanitizer, in their own build (scripts/test --tsan).
add_test(NAME thread_sanitizer COMMAND ${PROJECT_SOURCE_DIR}/scripts/test --tsan
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(thread_sanitizer PROPERTIES LABELS extensive TIMEOUT 7200)

# Every C++ file as .clang-format writes it (scripts/check_format).
add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format ${PROJECT_SOURCE_DIR})
set_tests_properties(format PROPERTIES LABELS quick)
