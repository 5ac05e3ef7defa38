# ftc_config: scenario files (yaml-cpp) <-> ftc::Scenario. The paper's example is embedded.
set(FTC_PAPER_YAML ${PROJECT_SOURCE_DIR}/scenarios/paper-example.yaml)
set(FTC_PAPER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_example_yaml.h)
add_custom_command(
  OUTPUT ${FTC_PAPER_HEADER}
  COMMAND ${CMAKE_COMMAND} -DIN=${FTC_PAPER_YAML} -DOUT=${FTC_PAPER_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${FTC_PAPER_YAML} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding scenarios/paper-example.yaml")
add_library(ftc_config src/scenario_yaml.cc src/inventory.cc src/yaml_checks.cc src/link_spec.cc ${FTC_PAPER_HEADER})
target_include_directories(ftc_config PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(ftc_config PUBLIC ftc_core PRIVATE yaml-cpp)
ftc_warnings(ftc_config)

ftc_test(ftc_config_test SOURCES tests/scenario_yaml_test.cc tests/inventory_test.cc LIBS ftc_config LABELS unit)
target_compile_definitions(ftc_config_test PRIVATE FTC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
target_compile_definitions(ftc_config_test PRIVATE FTC_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
