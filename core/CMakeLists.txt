# ftc_core: the paper's math. Eigen only: no DDS, no logging, no parsing.
add_library(ftc_core
  src/agent.cc
  src/batch.cc
  src/batch_implicit.cc
  src/controller.cc
  src/design.cc
  src/gamma.cc
  src/graph.cc
  src/link_model.cc
  src/metrics.cc
  src/networked_simulator.cc
  src/realtime_step.cc
  src/observer.cc
  src/scenario.cc
  src/signal.cc
  src/simulator.cc
  src/time_varying_gain.cc
  src/verify.cc
)
target_include_directories(ftc_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Installed and exported as ftc::core (cmake/ftc_install.cmake): find_package(ftc) downstream.
set_target_properties(ftc_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
add_library(ftc::core ALIAS ftc_core)
find_package(Threads REQUIRED)
target_link_libraries(ftc_core PUBLIC Eigen3::Eigen Threads::Threads)
# The batched engine's lane loops: vectorised (sqrt without errno; selects may evaluate both
# sides: no trap handlers, IEEE results unchanged), never fused multiply-adds,
# so that every lane rounds as the scalar laws do (core/include/ftc/batch.h).
set_source_files_properties(src/batch.cc src/batch_implicit.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
ftc_warnings(ftc_core)

ftc_test(ftc_core_test
  SOURCES
    tests/gamma_test.cc
    tests/power_test.cc
    tests/graph_test.cc
    tests/switching_test.cc
    tests/laws_test.cc
    tests/time_varying_gain_test.cc
    tests/design_test.cc
    tests/resolvent_test.cc
    tests/simulator_test.cc
    tests/late_inputs_test.cc
    tests/link_model_test.cc
    tests/metrics_test.cc
    tests/networked_simulator_test.cc
    tests/batch_test.cc
    tests/formation_test.cc
    tests/axes_test.cc
    tests/verify_test.cc
  LIBS ftc_core
  LABELS unit)
