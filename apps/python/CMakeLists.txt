# The `monolss` Python package: the native module _monolss (pybind11) and the pure-Python parts
# (monolss/), laid out in BUILD/python so that PYTHONPATH=BUILD/python imports it, and installed
# into PREFIX/${MONOLSS_PYTHON_INSTALL_DIR}. Debian's python3 by default: numpy and pytest come
# from Debian's packages.
set(MONOLSS_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package installs, relative to the prefix (Debian's python3 reads /usr/lib/python3/dist-packages)")

set(python_dir ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(_monolss module.cc annotations.cc detection.cc evaluation.cc refinement.cc submission.cc synthetic.cc)
target_include_directories(_monolss PRIVATE ${MONOLSS_INCLUDE_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(_monolss PRIVATE monolss_pipeline monolss_core monolss_eval monolss_synth monolss_geometry
                      monolss_detect opencv_imgproc)
set_target_properties(_monolss PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${python_dir}/monolss
                      INSTALL_RPATH "$ORIGIN/../../..")  # PREFIX/lib/python3/dist-packages/monolss -> PREFIX/lib

file(GLOB_RECURSE python_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS monolss/*.py monolss/*.pyi)
foreach(source IN LISTS python_sources)
  configure_file(${source} ${python_dir}/${source} COPYONLY)
  get_filename_component(folder ${source} DIRECTORY)
  install(FILES ${source} DESTINATION ${MONOLSS_PYTHON_INSTALL_DIR}/${folder})
endforeach()
install(TARGETS _monolss LIBRARY DESTINATION ${MONOLSS_PYTHON_INSTALL_DIR}/monolss)
