# The Python module `forsense3d` (pybind11 from Debian's pybind11-dev, for Debian's python3):
# the native part _core, assembled with the package's Python files in
# ${CMAKE_BINARY_DIR}/python/forsense3d (PYTHONPATH=build/python; scripts/test.sh registers it).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, whatever else is first on PATH
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "forsense3d: no Python module (needs python3-dev and pybind11-dev)")
  return()
endif()

set(FORSENSE3D_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/forsense3d)
pybind11_add_module(forsense3d_python MODULE NO_EXTRAS module.cpp)  # no LTO: a quiet link
set_target_properties(forsense3d_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${FORSENSE3D_PYTHON_DIR})
target_link_libraries(forsense3d_python PRIVATE forsense3d forsense3d_synth TBB::tbb)
target_compile_options(forsense3d_python PRIVATE ${FORSENSE3D_WARNINGS})
# The package's Python files beside it, copied again whenever one changes.
set(FORSENSE3D_PYTHON_FILES __init__.py)
set(FORSENSE3D_PYTHON_COPIES)
foreach(f ${FORSENSE3D_PYTHON_FILES})
  add_custom_command(OUTPUT ${FORSENSE3D_PYTHON_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/forsense3d/${f}
                             ${FORSENSE3D_PYTHON_DIR}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/forsense3d/${f})
  list(APPEND FORSENSE3D_PYTHON_COPIES ${FORSENSE3D_PYTHON_DIR}/${f})
endforeach()
add_custom_target(forsense3d_python_files ALL DEPENDS ${FORSENSE3D_PYTHON_COPIES})
add_dependencies(forsense3d_python forsense3d_python_files)
set(FORSENSE3D_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "Python for the module's tests")
