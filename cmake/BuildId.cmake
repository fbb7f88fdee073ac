# cmake -DSOURCE=dir -DOUT=file -P BuildId.cmake: writes the header with the commit the sources
# are at (git describe, "-dirty" for uncommitted changes), rewritten only when it changes, so a
# build at the same commit recompiles nothing.
execute_process(COMMAND git describe --tags --always --dirty
                WORKING_DIRECTORY ${SOURCE}
                OUTPUT_VARIABLE id OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc EQUAL 0 OR id STREQUAL "")
  set(id "not from a git checkout")
endif()
file(WRITE ${OUT}.new "#pragma once\n#define QOCSIM_BUILD_ID \"${id}\"\n")
configure_file(${OUT}.new ${OUT} COPYONLY)
file(REMOVE ${OUT}.new)
