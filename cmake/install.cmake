# Installing forsense3d (`cmake --install`) and packaging it for Debian (`cpack`, through
# scripts/package.sh): the command line, one shared library holding every layer
# (libforsense3d.so: the layers' static libraries whole, so a program links one library and
# none of the third-party ones it uses inside), the layers' headers, a CMake package
# (find_package(forsense3d CONFIG): forsense3d::forsense3d and one imported target per layer,
# forsense3d::core ... forsense3d::viz, each that library with the headers), a pkg-config file
# and the Python module.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FORSENSE3D_LAYERS core io lifting measure results walkby eval)
set(FORSENSE3D_ALL_ARCHIVES)
foreach(layer ${FORSENSE3D_LAYERS})
  list(APPEND FORSENSE3D_ALL_ARCHIVES forsense3d_${layer})
endforeach()
list(APPEND FORSENSE3D_ALL_ARCHIVES forsense3d_synth forsense3d_viz)

add_library(forsense3d_shared SHARED ${PROJECT_SOURCE_DIR}/cmake/package/library.cpp)
set_target_properties(forsense3d_shared PROPERTIES OUTPUT_NAME forsense3d
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      EXPORT_NAME forsense3d)
# Every archive's members in whole, then the archives as targets again: that links what they
# use themselves (OpenCV, PCL, Ceres, VTK, SQLite, GDAL, ROS, TBB) and builds them first.
set(FORSENSE3D_WHOLE_ARCHIVES)
foreach(a ${FORSENSE3D_ALL_ARCHIVES})
  list(APPEND FORSENSE3D_WHOLE_ARCHIVES "$<TARGET_FILE:${a}>")
endforeach()
target_link_libraries(forsense3d_shared
  PRIVATE -Wl,--whole-archive ${FORSENSE3D_WHOLE_ARCHIVES} -Wl,--no-whole-archive
          ${FORSENSE3D_ALL_ARCHIVES}
  INTERFACE Eigen3::Eigen)
target_link_options(forsense3d_shared PRIVATE -Wl,--no-undefined)
target_include_directories(forsense3d_shared INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS forsense3d_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS forsense3d_shared EXPORT forsense3dTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(layer ${FORSENSE3D_LAYERS})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/libforsense3d/${layer}/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/datasets/include/ ${PROJECT_SOURCE_DIR}/viz/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(FORSENSE3D_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/forsense3d)
install(EXPORT forsense3dTargets NAMESPACE forsense3d:: DESTINATION ${FORSENSE3D_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/package/forsense3dConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/forsense3dConfig.cmake INSTALL_DESTINATION ${FORSENSE3D_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/forsense3dConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/forsense3dConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/forsense3dConfigVersion.cmake
        DESTINATION ${FORSENSE3D_CMAKE_DIR})
configure_file(${PROJECT_SOURCE_DIR}/cmake/package/forsense3d.pc.in
               ${CMAKE_CURRENT_BINARY_DIR}/forsense3d.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/forsense3d.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The Python module, for Debian's python3.
if(TARGET forsense3d_python)
  # FORSENSE3D_PYTHON_INSTALL_DIR: libforsense3d/CMakeLists.txt (the modules are found from it)
  install(TARGETS forsense3d_python LIBRARY DESTINATION ${FORSENSE3D_PYTHON_INSTALL_DIR})
  install(FILES ${PROJECT_SOURCE_DIR}/tools/python/forsense3d/__init__.py
          DESTINATION ${FORSENSE3D_PYTHON_INSTALL_DIR})
endif()

# The Debian package: forsense3d_VERSION_amd64.deb, its library dependencies found by
# dpkg-shlibdeps, Eigen's headers (the installed headers include them) and numpy.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME forsense3d)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "forsense3d maintainers <forsense3d@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Standing-tree stem diameters, straightness and volume from depth cameras")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev, python3-numpy")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)
