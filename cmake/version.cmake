# Writes OUT (a .cpp) with the project version and the git commit of SRC, and rewrites it only
# when they change, so that a build after a commit records the new commit.
#   cmake -DSRC=<source dir> -DOUT=<file> -DVERSION=<x.y.z> -P version.cmake
set(commit "unknown")
find_program(GIT git)
if(GIT)
  execute_process(COMMAND ${GIT} -C ${SRC} rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE head RESULT_VARIABLE rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND head)
    set(commit "${head}")
    execute_process(COMMAND ${GIT} -C ${SRC} status --porcelain --untracked-files=no
                    OUTPUT_VARIABLE changes RESULT_VARIABLE rc2 ERROR_QUIET)
    if(rc2 EQUAL 0 AND NOT changes STREQUAL "")
      set(commit "${commit}-modified")
    endif()
  endif()
endif()
set(text "// Written by cmake/version.cmake at build time.\n#include \"forsense3d/core/version.hpp\"\n\nnamespace forsense3d {\n\nconst char* ProjectVersion() { return \"${VERSION}\"; }\nconst char* GitCommit() { return \"${commit}\"; }\n\n}  // namespace forsense3d\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
