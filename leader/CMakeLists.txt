add_executable(ftc-leader main.cc)
target_link_libraries(ftc-leader PRIVATE ftc_dds CLI11::CLI11)
ftc_warnings(ftc-leader)
