# A program of someone else's, outside forsense3d's tree, built against the installed package
# (tests/install/check_install.sh).
cmake_minimum_required(VERSION 3.18)
project(forsense3d_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(forsense3d 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE forsense3d::io forsense3d::walkby)
