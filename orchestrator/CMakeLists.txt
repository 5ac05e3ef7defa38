# ftc: the command line and orchestrator.
find_package(NLopt REQUIRED)
add_library(ftc_cli src/cli_common.cc src/simulate_command.cc src/report_command.cc src/verify_command.cc
                    src/verify_csv.cc src/verify_results.cc src/verify_search.cc)
# mpirun -n K ftc verify (docs/verify.md): on when Debian's OpenMPI is there, or force with
# -DFTC_WITH_MPI=ON/OFF. Only the ftc executable links MPI (ftc_verify_ranks), not ftc_cli:
# the unit tests that link ftc_cli run without an MPI runtime.
find_package(MPI COMPONENTS CXX QUIET)
if(NOT DEFINED FTC_WITH_MPI)
  set(FTC_WITH_MPI ${MPI_CXX_FOUND})
endif()
set(FTC_WITH_MPI ${FTC_WITH_MPI} CACHE BOOL "ftc verify across MPI ranks (OpenMPI)")
add_library(ftc_verify_ranks src/verify_mpi.cc)
target_include_directories(ftc_verify_ranks PUBLIC include)
target_link_libraries(ftc_verify_ranks PUBLIC ftc_core)
ftc_warnings(ftc_verify_ranks)
if(FTC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(ftc_verify_ranks PRIVATE MPI::MPI_CXX)
  target_compile_definitions(ftc_verify_ranks PRIVATE FTC_WITH_MPI)
endif()
target_include_directories(ftc_cli PUBLIC include)
target_link_libraries(ftc_cli PUBLIC ftc_core ftc_config ftc_io PRIVATE ftc_version NLopt::nlopt)
ftc_warnings(ftc_cli)
# The report script sits where it is installed, relative to the executables (bin/../share/ftc),
# in the build tree as in an install prefix: ftc never names the source checkout.
configure_file(${PROJECT_SOURCE_DIR}/report/ftc_report.py ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/ftc/ftc_report.py COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/report/ftc_verify_report.py ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/ftc/ftc_verify_report.py COPYONLY)
target_compile_definitions(ftc_cli PRIVATE FTC_DATADIR_FROM_BIN="../${CMAKE_INSTALL_DATADIR}/ftc")

add_executable(ftc src/main.cc)
target_link_libraries(ftc PRIVATE ftc_cli ftc_verify_ranks ftc_version CLI11::CLI11)
if(FTC_WITH_DDS)
  target_sources(ftc_cli PRIVATE src/run_command.cc src/run_conflicts.cc src/process_group.cc src/launch_plan.cc src/run_monitor.cc
                                 src/run_collect.cc src/run_report.cc src/control_delay.cc src/status_gate.cc src/collect_command.cc src/security.cc)
  target_link_libraries(ftc_cli PUBLIC ftc_dds)
  target_compile_definitions(ftc PRIVATE FTC_WITH_DDS)
  target_link_libraries(ftc PRIVATE CLI11::CLI11)
endif()
ftc_warnings(ftc)

# Unit tests of the orchestrator's parts (plan, supervise, collect, report) and its processes.
if(FTC_WITH_DDS)
  ftc_test(ftc_orchestrator_test
    SOURCES tests/launch_plan_test.cc tests/run_monitor_test.cc tests/run_collect_report_test.cc
            tests/process_group_test.cc tests/security_test.cc tests/run_conflicts_test.cc
    LIBS ftc_cli LABELS unit)
  ftc_test(ftc_security_participant_test SOURCES tests/security_participant_test.cc LIBS ftc_cli LABELS dds)
endif()
