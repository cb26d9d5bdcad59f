# Every header of pdm has an include guard and no `#pragma once`.
# Why: ccache may return the tests' precompiled header built from sources
# that differ only in comments (its preprocessor mode drops them). GCC then
# no longer recognises a `#pragma once` header as the one in the
# precompiled header and includes it twice; a guard macro still stops it.
# Run: cmake -DPDM_SOURCE_DIR=<checkout> -P tests/header_guards.cmake
file(GLOB_RECURSE headers
     ${PDM_SOURCE_DIR}/include/*.hpp ${PDM_SOURCE_DIR}/tests/*.hpp ${PDM_SOURCE_DIR}/examples/*.hpp
     ${PDM_SOURCE_DIR}/bench/*.hpp)
list(REMOVE_ITEM headers ${PDM_SOURCE_DIR}/tests/pch.hpp)  # the precompiled header itself
set(bad "")
foreach(header IN LISTS headers)
  file(READ ${header} text)
  string(REGEX MATCH "\n#ifndef ([A-Z0-9_]+)\n#define ([A-Z0-9_]+)\n" guard "\n${text}")
  if(text MATCHES "#pragma once" OR NOT guard OR NOT CMAKE_MATCH_1 STREQUAL CMAKE_MATCH_2
     OR NOT text MATCHES "#endif  // ${CMAKE_MATCH_1}\n$")
    list(APPEND bad ${header})
  endif()
endforeach()
list(LENGTH headers checked)
if(bad)
  list(JOIN bad "\n  " bad)
  message(FATAL_ERROR "headers without an include guard (#ifndef X / #define X ... #endif  // X):\n  ${bad}")
endif()
message(STATUS "${checked} headers have include guards")
