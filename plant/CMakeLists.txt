add_executable(ftc-plant main.cc)
target_link_libraries(ftc-plant PRIVATE ftc_dds CLI11::CLI11)
ftc_warnings(ftc-plant)
