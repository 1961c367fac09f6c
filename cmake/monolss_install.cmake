# What `cmake --install` and the Debian packages ship: the programs, the libraries (shared by default,
# with SONAMEs), the public headers under include/monolss/, a CMake package with one component per
# library group, and pkg-config files.
#
#   CMake component  targets                                         public dependencies
#   core             monolss::core monolss::eval monolss::synth      Eigen3, OpenCV (core, imgproc), Threads
#   geometry         monolss::geometry                               core
#   detect           monolss::detect monolss::torchio                core
#   pipeline         monolss::pipeline monolss::video_io             core, geometry, detect
#   train            monolss::train monolss::train_data              detect, Torch (only with MONOLSS_WITH_TORCH)
#
# Every file belongs to one install component, and scripts/build-debs makes one Debian package of
# each (packaging/debian/control):
#
#   install component  Debian package    holds
#   libs               libmonolss0.2     the runtime libraries, but training's
#   dev                libmonolss-dev    headers, the libraries' .so links, the CMake package, pkg-config
#   cli                monolss           the monolss program and its video module: no LibTorch
#   train              monolss-train     monolss-train, training's libraries and CMake targets (LibTorch)
#   python             python3-monolss   the Python package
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
  # Training's libraries go with monolss-train, whole: whoever links them has LibTorch anyway.
  if(component STREQUAL "train")
    set(runtime_part train)
    set(dev_part train)
  else()
    set(runtime_part libs)
    set(dev_part dev)
  endif()
  install(TARGETS ${MONOLSS_COMPONENT_${component}} EXPORT monolss-${component}-targets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${runtime_part} NAMELINK_COMPONENT ${dev_part}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${dev_part})
  install(EXPORT monolss-${component}-targets NAMESPACE monolss:: DESTINATION ${MONOLSS_CMAKE_DIR}
          COMPONENT ${dev_part})
endforeach()

# Public headers only (MONOLSS_PUBLIC_HEADERS, top-level CMakeLists): every internal/ stays behind.
foreach(header IN LISTS MONOLSS_PUBLIC_HEADERS)
  get_filename_component(folder ${header} DIRECTORY)
  install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/monolss/${folder} COMPONENT dev)
endforeach()

install(TARGETS monolss RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
# The video module the program loads on first use (apps/video_io.h).
install(TARGETS monolss_video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/monolss COMPONENT cli)
if(MONOLSS_WITH_TORCH)
  install(TARGETS monolss-train RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT train)
endif()

configure_package_config_file(cmake/monolssConfig.cmake.in ${CMAKE_BINARY_DIR}/monolssConfig.cmake
                              INSTALL_DESTINATION ${MONOLSS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/monolssConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)  # 0.x: minor versions break the API
install(FILES ${CMAKE_BINARY_DIR}/monolssConfig.cmake ${CMAKE_BINARY_DIR}/monolssConfigVersion.cmake
        DESTINATION ${MONOLSS_CMAKE_DIR} COMPONENT dev)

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
  install(FILES ${CMAKE_BINARY_DIR}/monolss-${component}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
endforeach()

# Under /usr the dynamic loader finds our libraries by itself: no RPATH there (Debian policy). The
# RPATHs elsewhere ($ORIGIN/../lib) keep a --prefix install relocatable.
install(CODE [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    foreach(file IN LISTS CMAKE_INSTALL_MANIFEST_FILES)
      set(file "$ENV{DESTDIR}${file}")
      if(file MATCHES "/bin/monolss[^/]*$|\\.so[.0-9]*$" AND NOT IS_SYMLINK "${file}")
        file(RPATH_REMOVE FILE "${file}")
      endif()
    endforeach()
  endif()
]] ALL_COMPONENTS)
