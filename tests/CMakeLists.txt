# Integration tests on localhost (ctest label "integration"): every executable's smoke test,
# lock-step against simulate bit for bit, failures (dead, hung, missing, Ctrl-C), hostile peers
# (forged samples, STOP, status, floods), ftc collect, a full disk (tmpfs), cleanup (no process,
# no shared-memory segment left) and loopback-only traffic.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

if(FTC_WITH_DDS)
  add_executable(ftc-inject tools/ftc_inject.cc)
  target_link_libraries(ftc-inject PRIVATE ftc_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
  ftc_warnings(ftc-inject)
endif()

set(FTC_IT_ENV "FTC_BIN=${CMAKE_BINARY_DIR}/bin;FTC_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios;FTC_BUILD=${CMAKE_BINARY_DIR};FTC_SOURCE=${PROJECT_SOURCE_DIR}")
function(ftc_integration name)
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/${name}.py)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${FTC_IT_ENV}" LABELS integration TIMEOUT 900 RUN_SERIAL TRUE)
endfunction()

ftc_integration(test_cli)
ftc_integration(test_report)
ftc_integration(test_install)
if(FTC_WITH_DDS)
  ftc_integration(test_smoke_processes)
  ftc_integration(test_lockstep_equals_simulate)
  ftc_integration(test_failures)
  ftc_integration(test_hostile)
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
endif()
