# What `cmake --install` and `cpack -G DEB` ship: the programs, the libraries (shared by default,
# with SONAMEs), the public headers under include/monolss/, a CMake package with one component per
# library group, and pkg-config files.
#
#   component  targets                                         public dependencies
#   core       monolss::core monolss::eval monolss::synth      Eigen3, OpenCV (core, imgproc), Threads
#   geometry   monolss::geometry                               core
#   detect     monolss::detect monolss::torchio                core
#   pipeline   monolss::pipeline monolss::video_io             core, geometry, detect
#   train      monolss::train monolss::train_data              detect, Torch (only with MONOLSS_WITH_TORCH)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MONOLSS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/monolss)
set(MONOLSS_COMPONENT_core monolss_core monolss_eval monolss_synth)
set(MONOLSS_COMPONENT_geometry monolss_geometry)
set(MONOLSS_COMPONENT_detect monolss_torchio monolss_detect)
set(MONOLSS_COMPONENT_pipeline monolss_pipeline monolss_video_io)
set(MONOLSS_COMPONENT_train monolss_train_data)
if(MONOLSS_WITH_TORCH)
  list(APPEND MONOLSS_COMPONENT_train monolss_train)
endif()
set(MONOLSS_COMPONENTS core geometry detect pipeline train)

foreach(component IN LISTS MONOLSS_COMPONENTS)
  foreach(target IN LISTS MONOLSS_COMPONENT_${component})
    string(REPLACE "monolss_" "" export_name ${target})
    set_target_properties(${target} PROPERTIES
      EXPORT_NAME ${export_name}
      VERSION ${PROJECT_VERSION}
      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  endforeach()
  install(TARGETS ${MONOLSS_COMPONENT_${component}} EXPORT monolss-${component}-targets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT monolss-${component}-targets NAMESPACE monolss:: DESTINATION ${MONOLSS_CMAKE_DIR})
endforeach()

# Public headers only (MONOLSS_PUBLIC_HEADERS, top-level CMakeLists): every internal/ stays behind.
foreach(header IN LISTS MONOLSS_PUBLIC_HEADERS)
  get_filename_component(folder ${header} DIRECTORY)
  install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/monolss/${folder})
endforeach()

install(TARGETS monolss RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The video module the program loads on first use (apps/video_io.h).
install(TARGETS monolss_video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/monolss)
if(MONOLSS_WITH_TORCH)
  install(TARGETS monolss-train RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

configure_package_config_file(cmake/monolssConfig.cmake.in ${CMAKE_BINARY_DIR}/monolssConfig.cmake
                              INSTALL_DESTINATION ${MONOLSS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/monolssConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)  # 0.x: minor versions break the API
install(FILES ${CMAKE_BINARY_DIR}/monolssConfig.cmake ${CMAKE_BINARY_DIR}/monolssConfigVersion.cmake
        DESTINATION ${MONOLSS_CMAKE_DIR})

# pkg-config: monolss-core, monolss-geometry, monolss-detect (training needs LibTorch's CMake package).
set(MONOLSS_PC_core_LIBS "-lmonolss_core -lmonolss_eval -lmonolss_synth")
set(MONOLSS_PC_core_REQUIRES "eigen3 opencv4")
set(MONOLSS_PC_geometry_LIBS "-lmonolss_geometry")
set(MONOLSS_PC_geometry_REQUIRES "monolss-core")
set(MONOLSS_PC_detect_LIBS "-lmonolss_detect -lmonolss_torchio")
set(MONOLSS_PC_detect_REQUIRES "monolss-core")
file(RELATIVE_PATH PC_RELATIVE_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)  # relocatable: --prefix P works
foreach(component core geometry detect)
  set(PC_COMPONENT ${component})
  set(PC_LIBS ${MONOLSS_PC_${component}_LIBS})
  set(PC_REQUIRES ${MONOLSS_PC_${component}_REQUIRES})
  configure_file(cmake/monolss.pc.in ${CMAKE_BINARY_DIR}/monolss-${component}.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/monolss-${component}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# The Debian package: `cpack -G DEB` in the build directory.
set(CPACK_PACKAGE_NAME monolss)
set(CPACK_PACKAGE_VENDOR "monolss")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "MonoLSS monocular 3D detection, Ceres box refinement and KITTI evaluation in C++")
set(CPACK_PACKAGE_DESCRIPTION
    "The monolss command (detect, refine, eval, submit, synth, train), its libraries, public headers, CMake package and pkg-config files.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "monolss developers <monolss@example.org>" CACHE STRING
    "The .deb's Maintainer field (set your own when you distribute a package)")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
