# Types from IDL via fastddsgen, generated at build time (not committed: not reproducible).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(FTC_IDL ${CMAKE_CURRENT_SOURCE_DIR}/ftc_msgs.idl)
set(FTC_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(FTC_GEN_SOURCES
  ${FTC_GEN_DIR}/ftc_msgs.cxx
  ${FTC_GEN_DIR}/ftc_msgsPubSubTypes.cxx)
set(FTC_GEN_HEADERS
  ${FTC_GEN_DIR}/ftc_msgs.h
  ${FTC_GEN_DIR}/ftc_msgsPubSubTypes.h)
add_custom_command(
  OUTPUT ${FTC_GEN_SOURCES} ${FTC_GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FTC_GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${FTC_GEN_DIR} ${FTC_IDL}
  DEPENDS ${FTC_IDL}
  COMMENT "fastddsgen ftc_msgs.idl"
  VERBATIM)
add_library(ftc_msgs ${FTC_GEN_SOURCES})
target_include_directories(ftc_msgs SYSTEM PUBLIC ${FTC_GEN_DIR})
target_link_libraries(ftc_msgs PUBLIC fastrtps fastcdr)
set_target_properties(ftc_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
