add_executable(ftc-agents main.cc)
target_link_libraries(ftc-agents PRIVATE ftc_dds CLI11::CLI11)
ftc_warnings(ftc-agents)
