# The layers' check (tests/CMakeLists.txt, CodeShape.AnUpwardIncludeFailsTheBuild): the same file,
# which includes a measure header, must build in a target that links the measure layer and fail
# in one that links only the io layer, for the header not being found.
# cmake -DBUILD=<build dir> -P check_layers.cmake
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD} --target forsense3d_layer_check_above
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the measure layer's own header does not build above it:\n${out}${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD} --target forsense3d_layer_check
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "the io layer built with a measure header included: the layers leak")
endif()
string(FIND "${out}${err}" "forsense3d/measure/frame.hpp" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the io layer's check failed, but not for the measure header:\n${out}${err}")
endif()
message(STATUS "the io layer cannot include the measure layer's headers")
