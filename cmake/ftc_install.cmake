# Installing ftc (`cmake --install build --prefix P`) and packaging it (`cpack -G DEB`).
#
# Layout under the prefix (the build tree has the same bin/ and share/ftc/, so ftc finds its data
# the same way in both, relative to its own executable: cli_common.h, DataDir):
#   bin/ftc, bin/ftc-leader, bin/ftc-follower, bin/ftc-plant
#   share/ftc/ftc_report.py, share/ftc/scenarios/, share/ftc/deploy/
#   include/ftc/*.h, lib/libftc_core.a, lib/cmake/ftc/ (find_package(ftc): the target ftc::core)
include(CMakePackageConfigHelpers)

set(FTC_EXECUTABLES ftc)
if(FTC_WITH_DDS)
  list(APPEND FTC_EXECUTABLES ftc-leader ftc-follower ftc-plant)
endif()
install(TARGETS ${FTC_EXECUTABLES} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/report/ftc_report.py ${PROJECT_SOURCE_DIR}/report/ftc_verify_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/ftc COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ftc/scenarios
        COMPONENT runtime FILES_MATCHING PATTERN "*.yaml")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ftc/deploy COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# ftc::core: the paper's observer, controller and design (Eigen only) for other CMake projects.
install(TARGETS ftc_core EXPORT ftcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/ftc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT runtime)
install(EXPORT ftcTargets NAMESPACE ftc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ftc COMPONENT runtime)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ftcConfig.cmake.in ${CMAKE_BINARY_DIR}/ftcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ftc)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ftcConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ftcConfig.cmake ${CMAKE_BINARY_DIR}/ftcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ftc COMPONENT runtime)

# The Debian package. Depends is computed by dpkg-shlibdeps from the libraries the executables
# link (Fast DDS, fastcdr, yaml-cpp, OpenSSL, libstdc++, ...): the Debian packages actually used.
# The report needs python3-matplotlib at run time; building against ftc::core needs Eigen.
set(CPACK_PACKAGE_NAME ftc)
set(CPACK_PACKAGE_VENDOR "ftc")
set(CPACK_PACKAGE_CONTACT "ftc maintainers <ftc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "fixed-time leader-follower consensus of second-order agents over Fast DDS")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, libeigen3-dev, fastdds-tools")
set(CPACK_GENERATOR DEB)
include(CPack)
