# ftc_io: trajectory.csv and summary.json, shared by every driver, and the one logging setup.
add_library(ftc_io src/run_output.cc src/axes_output.cc src/records.cc src/loop_stats.cc src/stop_signal.cc src/logging.cc)
target_include_directories(ftc_io PUBLIC include)
target_link_libraries(ftc_io PUBLIC ftc_core nlohmann_json::nlohmann_json spdlog::spdlog CLI11::CLI11)
ftc_warnings(ftc_io)

ftc_test(ftc_io_test SOURCES tests/run_output_test.cc tests/records_test.cc tests/guarded_main_test.cc LIBS ftc_io LABELS unit)
