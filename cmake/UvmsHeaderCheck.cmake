# One header's self-containment check, with a cache of the checks that passed:
#
#     cmake -P UvmsHeaderCheck.cmake -- <stamp> <cache dir | -> <source root> <compiler> <args...>
#
# runs `<compiler> <args...> -fsyntax-only` (args: the flags and the translation unit) and touches
# <stamp> when it passes. The check costs about a second to thirty (the front end instantiating
# Eigen's templates), the preprocessor a fraction of a second: the preprocessed text, without line
# markers and with <source root> removed (two clones then give the same text), hashed with the
# compiler's version and the flags, names a file in <cache dir> written after a check that
# passed. When that file exists the same text has passed with the same compiler: the check is
# not run again. "-" as the cache directory: always check.
cmake_minimum_required(VERSION 3.16)  # list(POP_FRONT)

# the arguments after "--" (cmake itself would read -Werror and the like before it)
set(argv "")
set(seen_separator FALSE)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE 1 ${last})
  if(seen_separator)
    list(APPEND argv "${CMAKE_ARGV${i}}")
  elseif(CMAKE_ARGV${i} STREQUAL "--")
    set(seen_separator TRUE)
  endif()
endforeach()
list(POP_FRONT argv stamp cache root compiler)
set(args ${argv})

set(key "")
if(NOT cache STREQUAL "-")
  execute_process(COMMAND "${compiler}" ${args} -E -P
    OUTPUT_VARIABLE text ERROR_QUIET RESULT_VARIABLE rc)
  execute_process(COMMAND "${compiler}" --version OUTPUT_VARIABLE version ERROR_QUIET)
  if(rc EQUAL 0)
    string(REPLACE "${root}" "" text "${text}")
    string(REPLACE "${root}" "" flags "${args}")
    string(SHA256 key "${version}\n${flags}\n${text}")
    if(EXISTS "${cache}/${key}")
      file(TOUCH "${stamp}")
      return()
    endif()
  endif()
endif()

execute_process(COMMAND "${compiler}" ${args} -fsyntax-only RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  list(GET args -1 tu)
  message(FATAL_ERROR "header check failed: ${tu}")
endif()
if(key)
  file(MAKE_DIRECTORY "${cache}")
  file(TOUCH "${cache}/${key}")
endif()
file(TOUCH "${stamp}")
