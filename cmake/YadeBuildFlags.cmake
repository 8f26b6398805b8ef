# Read the compile definitions, include directories and flags that YADE's own build used for
# its pkg/dem plugin library, so that this plugin's class layouts match the YADE it is loaded
# into. Nothing here is a hand-kept copy: it is parsed from the YADE build directory.
#
# In:  YADE_BUILD_DIR, YADE_PREFIX
# Out: YADE_CXX_DEFINES, YADE_CXX_INCLUDES, YADE_CXX_FLAGS (lists), YADE_LINK_LIBS (list),
#      YADE_LIB_DIR (where YADE loads plugins from), YADE_EXECUTABLE.

set(_flags_file "${YADE_BUILD_DIR}/CMakeFiles/pkg_dem.dir/flags.make")
set(_link_file "${YADE_BUILD_DIR}/CMakeFiles/pkg_dem.dir/link.txt")
foreach(_f "${_flags_file}" "${_link_file}")
  if(NOT EXISTS "${_f}")
    message(FATAL_ERROR "YADE_BUILD_DIR=${YADE_BUILD_DIR} is not a configured YADE build directory: ${_f} not found")
  endif()
endforeach()

file(STRINGS "${_flags_file}" _lines)
foreach(_line IN LISTS _lines)
  if(_line MATCHES "^CXX_DEFINES = (.*)$")
    separate_arguments(_defs UNIX_COMMAND "${CMAKE_MATCH_1}")
  elseif(_line MATCHES "^CXX_INCLUDES = (.*)$")
    separate_arguments(_incs UNIX_COMMAND "${CMAKE_MATCH_1}")
  elseif(_line MATCHES "^CXX_FLAGS = (.*)$")
    separate_arguments(_cflags UNIX_COMMAND "${CMAKE_MATCH_1}")
  endif()
endforeach()
set(YADE_CXX_DEFINES "")
foreach(_d IN LISTS _defs)
  string(REGEX REPLACE "^-D" "" _d "${_d}")
  if(NOT _d MATCHES "_EXPORTS$")   # the export macro of YADE's own target
    list(APPEND YADE_CXX_DEFINES "${_d}")
  endif()
endforeach()
set(YADE_CXX_INCLUDES "")
foreach(_i IN LISTS _incs)
  string(REGEX REPLACE "^-I" "" _i "${_i}")
  list(APPEND YADE_CXX_INCLUDES "${_i}")
endforeach()
set(YADE_CXX_FLAGS "${_cflags}")

# Libraries YADE linked its plugin against (boost); the YADE libraries themselves are added by
# the caller from YADE_LIB_DIR so that loading this plugin pulls them in first.
file(READ "${_link_file}" _link)
separate_arguments(_link UNIX_COMMAND "${_link}")
set(YADE_LINK_LIBS "")
foreach(_t IN LISTS _link)
  if(_t MATCHES "^/.*\\.so$" OR _t MATCHES "^-l")
    list(APPEND YADE_LINK_LIBS "${_t}")
  endif()
endforeach()
list(REMOVE_DUPLICATES YADE_LINK_LIBS)

file(GLOB _libdirs LIST_DIRECTORIES true "${YADE_PREFIX}/lib/*/yade-*" "${YADE_PREFIX}/lib/yade-*")
list(LENGTH _libdirs _n)
if(NOT _n EQUAL 1)
  message(FATAL_ERROR "expected one YADE library directory under ${YADE_PREFIX}/lib, found: '${_libdirs}' (is YADE installed there?)")
endif()
set(YADE_LIB_DIR "${_libdirs}")
# the launcher alone: not yade-<version>-batch, nor the yade-<version>.py copy beside it
file(GLOB YADE_EXECUTABLE "${YADE_PREFIX}/bin/yade-*")
list(FILTER YADE_EXECUTABLE EXCLUDE REGEX "(batch|\\.py)$")
list(LENGTH YADE_EXECUTABLE _n)
if(NOT _n EQUAL 1)
  message(FATAL_ERROR "expected one YADE launcher in ${YADE_PREFIX}/bin, found: '${YADE_EXECUTABLE}'")
endif()
