# The `monolss` Python package: the native module _monolss (pybind11) and the pure-Python parts
# (monolss/), laid out in BUILD/python so that PYTHONPATH=BUILD/python imports it. `cmake --install`
# puts it where the install prefix's Python looks (python_install_dir.py, asked at install time with
# the prefix of that install): lib/python3/dist-packages under /usr (Debian), lib/python3.X/
# dist-packages under /usr/local, lib/python3.X/site-packages elsewhere (a venv, /opt/...).
# MONOLSS_PYTHON_PACKAGE_DIR, when set, is used instead. Debian's python3 by default: numpy and
# pytest come from Debian's packages.
set(MONOLSS_PYTHON_PACKAGE_DIR "" CACHE STRING
    "Where the Python package installs, relative to the prefix (empty: where the prefix's Python looks)")
set(python_dir ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(_monolss module.cc annotations.cc detection.cc evaluation.cc refinement.cc submission.cc synthetic.cc)
target_include_directories(_monolss PRIVATE ${MONOLSS_INCLUDE_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(_monolss PRIVATE monolss_pipeline monolss_core monolss_eval monolss_synth monolss_geometry
                      monolss_detect opencv_imgproc)
set_target_properties(_monolss PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${python_dir}/monolss
                      INSTALL_RPATH "$ORIGIN/../../..")  # PREFIX/lib/python3/dist-packages/monolss -> PREFIX/lib

file(GLOB_RECURSE python_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS monolss/*.py monolss/*.pyi monolss/py.typed)
foreach(source IN LISTS python_sources)
  configure_file(${source} ${python_dir}/${source} COPYONLY)
endforeach()

# The stubs of the native module (monolss/_monolss/*.pyi), from its pybind11 signatures.
set(stubs ${python_dir}/monolss/_monolss/__init__.pyi ${python_dir}/monolss/_monolss/synth.pyi)
add_custom_command(OUTPUT ${stubs}
                   COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py" "${python_dir}"
                   DEPENDS _monolss make_stubs.py monolss/_signatures.py
                   COMMENT "Writing the stubs of monolss._monolss" VERBATIM)
add_custom_target(monolss_python_stubs ALL DEPENDS ${stubs})

if(MONOLSS_PYTHON_PACKAGE_DIR)
  install(CODE "set(MONOLSS_PYTHON_DIR \"${MONOLSS_PYTHON_PACKAGE_DIR}\")" COMPONENT python)
else()
  install(CODE "
    execute_process(COMMAND \"${Python_EXECUTABLE}\" \"${CMAKE_CURRENT_SOURCE_DIR}/python_install_dir.py\" \"\${CMAKE_INSTALL_PREFIX}\"
                    OUTPUT_VARIABLE MONOLSS_PYTHON_DIR OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)"
          COMPONENT python)
endif()
foreach(source IN LISTS python_sources)
  get_filename_component(folder ${source} DIRECTORY)
  install(FILES ${source} DESTINATION "\${MONOLSS_PYTHON_DIR}/${folder}" COMPONENT python)
endforeach()
install(DIRECTORY ${python_dir}/monolss/_monolss DESTINATION "\${MONOLSS_PYTHON_DIR}/monolss" COMPONENT python
        FILES_MATCHING PATTERN "*.pyi")
# (The module is three folders below PREFIX/lib in every layout above, as its RPATH says.)
install(TARGETS _monolss LIBRARY DESTINATION "\${MONOLSS_PYTHON_DIR}/monolss" COMPONENT python)
