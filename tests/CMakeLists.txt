# Integration tests on localhost (ctest label "integration"): every executable's smoke test,
# lock-step against simulate bit for bit, failures (dead, hung, missing, Ctrl-C), hostile peers
# (forged samples, STOP, status, floods), ftc collect, a full disk (tmpfs), cleanup (no process,
# no shared-memory segment left) and loopback-only traffic.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

if(FTC_WITH_DDS)
  add_executable(ftc-inject tools/ftc_inject.cc)
  target_link_libraries(ftc-inject PRIVATE ftc_dds ftc_version CLI11::CLI11 nlohmann_json::nlohmann_json)
  ftc_warnings(ftc-inject)
  # Another vendor's DDS: an Eclipse Cyclone DDS subscriber with ROS 2's names and a type of
  # its own (cyclone/ros2_leader.idl, compiled by Cyclone's idlc; test_ros2_naming.py). Built
  # where Cyclone DDS is installed (scripts/install-deps.sh installs it; without it the test
  # skips, which CI counts as a failure).
  find_package(CycloneDDS QUIET)
  find_program(FTC_IDLC idlc)
  if(CycloneDDS_FOUND AND FTC_IDLC)
    enable_language(C)
    set(cyclone_out ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
    add_custom_command(OUTPUT ${cyclone_out}/ros2_leader.c ${cyclone_out}/ros2_leader.h
                       COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_out}
                       COMMAND ${FTC_IDLC} -o ${cyclone_out} ${CMAKE_CURRENT_SOURCE_DIR}/cyclone/ros2_leader.idl
                       DEPENDS cyclone/ros2_leader.idl VERBATIM)
    add_executable(ftc-cyclone-listener cyclone/leader_listener.c ${cyclone_out}/ros2_leader.c)
    target_include_directories(ftc-cyclone-listener PRIVATE ${cyclone_out})
    target_link_libraries(ftc-cyclone-listener PRIVATE CycloneDDS::ddsc)
    target_compile_options(ftc-cyclone-listener PRIVATE -Wall -Wextra -Werror)
  endif()
  # A plain Fast DDS subscriber with ROS 2's names (test_ros2_naming.py).
  add_executable(ftc-ros2-probe tools/ftc_ros2_probe.cc)
  target_link_libraries(ftc-ros2-probe PRIVATE ftc_msgs CLI11::CLI11)
  ftc_warnings(ftc-ros2-probe)
endif()

set(FTC_IT_ENV "FTC_BIN=${CMAKE_BINARY_DIR}/bin;FTC_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios;FTC_BUILD=${CMAKE_BINARY_DIR};FTC_SOURCE=${PROJECT_SOURCE_DIR}")
function(ftc_integration name)
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/${name}.py)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${FTC_IT_ENV}" LABELS integration TIMEOUT 900 RUN_SERIAL TRUE)
endfunction()

ftc_integration(test_cli)
ftc_integration(test_report)
ftc_integration(test_install)
ftc_integration(test_verify)
ftc_integration(test_dimensions)
if(FTC_WITH_MPI)
  ftc_integration(test_verify_mpi)
  set_property(TEST test_verify_mpi APPEND PROPERTY ENVIRONMENT "FTC_MPIEXEC=${MPIEXEC_EXECUTABLE}")
endif()
if(FTC_WITH_DDS)
  ftc_integration(test_smoke_processes)
  ftc_integration(test_lockstep_equals_simulate)
  ftc_integration(test_failures)
  ftc_integration(test_hostile)
  ftc_integration(test_agent_hosts)
  ftc_integration(test_collect)
  ftc_integration(test_secure)
  ftc_integration(test_loss)
  ftc_integration(test_agent_loss)
  ftc_integration(test_nft_loss)
  ftc_integration(test_full_disk)
  ftc_integration(test_loopback_only)
  ftc_integration(test_realtime)
  ftc_integration(test_multihost)
  ftc_integration(test_profiles)
  ftc_integration(test_logging)
  ftc_integration(test_outputs)
  ftc_integration(test_external_plant)
  ftc_integration(test_composition)
  ftc_integration(test_ros2_naming)
endif()
