add_executable(ftc-follower main.cc)
target_link_libraries(ftc-follower PRIVATE ftc_dds CLI11::CLI11)
ftc_warnings(ftc-follower)
