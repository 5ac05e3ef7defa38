cmake_minimum_required(VERSION 3.22)
project(ftc VERSION 0.1.0 LANGUAGES CXX)
# Line tables only (-g1) in RelWithDebInfo, the default build type: backtraces, gdb's `bt` and
# perf keep function, file and line, and the files that include Fast DDS's headers compile
# 25-45 % faster than with -g (orchestrator/src/run_command.cc 19.8 s -> 13.9 s, dds/src/
# realtime_nodes.cc 13.7 s -> 10.8 s, on the 2-core VM). Any other flags a user sets are kept.
if(CMAKE_CXX_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags of RelWithDebInfo builds" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(FTC_WERROR "Treat warnings as errors" OFF)
option(FTC_WITH_DDS "Build the DDS processes (needs Fast DDS)" ON)
set(FTC_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")

# Warnings for our own targets only (generated DDS code is compiled without -Werror).
set(FTC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(FTC_WERROR)
  list(APPEND FTC_WARNINGS -Werror)
endif()
# Bit-identical results across drivers: no contraction into FMA, no fast-math.
add_compile_options(-ffp-contract=off)
if(FTC_SANITIZE)
  # -g1 after Debug's -g: the sanitizers' reports need function, file and line, not variables.
  add_compile_options(-fsanitize=${FTC_SANITIZE} -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${FTC_SANITIZE})
  if(FTC_SANITIZE MATCHES "thread")
    # The batched engine's target_clones dispatch through an ifunc resolver, which runs before
    # ThreadSanitizer is set up and crashes it: under TSan the engine is built for the baseline
    # ISA only (the same code and bits, without the AVX clones).
    add_compile_definitions(FTC_NO_TARGET_CLONES)
  endif()
endif()

function(ftc_warnings target)
  target_compile_options(${target} PRIVATE ${FTC_WARNINGS})
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)
enable_testing()
include(GoogleTest)

# ftc_test(NAME SOURCES... LIBS ...): a GoogleTest executable registered with ctest.
function(ftc_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  ftc_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# ftc_version.h: the version and git commit, regenerated at every build (`--version` of every
# executable, and what agents report at discovery).
add_custom_target(ftc_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/ftc_version.h
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/ftc_version.h)
add_library(ftc_version INTERFACE)
target_include_directories(ftc_version INTERFACE $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
add_dependencies(ftc_version ftc_version_header)

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(io)
if(FTC_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(dds)
  add_subdirectory(leader)
  add_subdirectory(follower)
  add_subdirectory(plant)
  add_subdirectory(agents)
endif()
add_subdirectory(orchestrator)
add_subdirectory(tests)
add_subdirectory(bench)
include(cmake/ftc_install.cmake)
