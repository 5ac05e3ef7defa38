# A downstream project that uses ftc's math through find_package(ftc) (tests/integration/test_install.py
# builds it against an installed prefix).
cmake_minimum_required(VERSION 3.22)
project(ftc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ftc 0.1 REQUIRED)
add_executable(track_origin track_origin.cc)
target_link_libraries(track_origin PRIVATE ftc::core)
