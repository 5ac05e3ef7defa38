# ftc_dds: the one DDS adapter layer (participant, topics, QoS, translators) and the agent
# nodes built on it. Nothing outside this library and idl/ includes Fast DDS.
add_library(ftc_dds
  src/bus.cc
  src/lossy_transport.cc
  src/translate.cc
  src/node_common.cc
  src/run_key.cc
  src/follower_node.cc
  src/leader_node.cc
  src/plant_node.cc
  src/realtime_nodes.cc
  src/agent_host.cc
  src/shm_files.cc
)
target_include_directories(ftc_dds PUBLIC include)
find_package(OpenSSL REQUIRED)  # IdentityGuidPrefix: the identity in a secure GUID (bus.h)
target_link_libraries(ftc_dds PUBLIC ftc_msgs ftc_core ftc_config ftc_io spdlog::spdlog Threads::Threads CLI11::CLI11 OpenSSL::Crypto PRIVATE ftc_version)
ftc_warnings(ftc_dds)
# Every executable that links ftc_dds answers Fast DDS's gettid calls from a per-thread cache
# (src/gettid_cache.cc explains why; docs/dds.md has the figures).
option(FTC_GETTID_CACHE "Answer Debian Fast DDS's per-sample gettid calls from a thread-local cache" ON)
if(FTC_GETTID_CACHE)
  # Executables only: a static library that links ftc_dds (ftc_cli) would carry a second copy
  # of `syscall`, which a unity build can bundle with code an executable needs (a duplicate
  # definition at link time).
  target_sources(ftc_dds INTERFACE
    $<BUILD_INTERFACE:$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${CMAKE_CURRENT_SOURCE_DIR}/src/gettid_cache.cc>>)
  target_link_libraries(ftc_dds PUBLIC ${CMAKE_DL_LIBS})
endif()
# Generated headers trip -Wconversion/-Wshadow; they are included as SYSTEM headers.

ftc_test(ftc_dds_test SOURCES tests/translate_test.cc tests/run_key_test.cc tests/gettid_cache_test.cc tests/agent_host_test.cc tests/shm_files_test.cc tests/serve_period_test.cc tests/delay_line_test.cc tests/resend_wait_test.cc LIBS ftc_dds LABELS unit)
ftc_test(ftc_bus_test SOURCES tests/bus_test.cc LIBS ftc_dds LABELS dds)
ftc_test(ftc_driver_test SOURCES tests/lockstep_driver_test.cc LIBS ftc_dds LABELS dds)
ftc_test(ftc_no_alloc_test SOURCES tests/no_alloc_test.cc LIBS ftc_dds LABELS unit)
# The TSan gate's planted race (scripts/tsan.sh): only in ThreadSanitizer builds.
if(FTC_SANITIZE MATCHES "thread")
  add_executable(ftc_tsan_planted_race tests/tsan_planted_race.cc)
  target_link_libraries(ftc_tsan_planted_race PRIVATE ftc_dds)
  ftc_warnings(ftc_tsan_planted_race)
endif()
