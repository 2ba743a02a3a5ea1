# Options that depend on packages (docs/design.md section 1, "CMake options").
#
#   lpv_tracker_option_wanted(NAME DEFAULT OUT)
#     OUT = whether NAME is to be built if its dependencies are there: the user's value (cache
#     or a parent project's variable), else DEFAULT. Look for the dependencies only when it is.
#   lpv_tracker_option(NAME DOC DEFAULT [MISSING what...])
#     MISSING lists what was not found, each as "ODE (Debian: libode-dev)". Set by the user to ON
#     with something missing: configuring fails naming all of it. Left at its default: NAME
#     switches itself off with a STATUS line naming what is missing. NAME ends up ON or OFF in
#     the caller's scope (and in the cache, unless a parent project set it as a variable).
#
# "Set by the user" is a -DNAME=... (or a cache edit) differing from the value this function
# chose itself at the previous configure (kept in _LPV_TRACKER_AUTO_NAME), or a parent
# project's set(NAME ...) before add_subdirectory.

# Where NAME's value comes from: USER_VAR (a parent's variable), USER_CACHE or DEFAULT.
function(_lpv_tracker_option_source name out)
  if(DEFINED ${name} AND NOT DEFINED CACHE{${name}})
    set(${out} USER_VAR PARENT_SCOPE)
  elseif(DEFINED CACHE{${name}} AND (NOT DEFINED CACHE{_LPV_TRACKER_AUTO_${name}}
                                     OR NOT "$CACHE{${name}}" STREQUAL
                                            "$CACHE{_LPV_TRACKER_AUTO_${name}}"))
    set(${out} USER_CACHE PARENT_SCOPE)
  else()
    set(${out} DEFAULT PARENT_SCOPE)
  endif()
endfunction()

function(lpv_tracker_option_wanted name default out)
  _lpv_tracker_option_source(${name} _source)
  if(_source STREQUAL "USER_VAR")
    set(_value "${${name}}")
  elseif(_source STREQUAL "USER_CACHE")
    set(_value "$CACHE{${name}}")
  else()
    set(_value "${default}")
  endif()
  if(_value)
    set(${out} ON PARENT_SCOPE)
  else()
    set(${out} OFF PARENT_SCOPE)
  endif()
endfunction()

function(lpv_tracker_option name doc default)
  cmake_parse_arguments(PARSE_ARGV 3 _opt "" "" "MISSING")
  _lpv_tracker_option_source(${name} _source)
  lpv_tracker_option_wanted(${name} ${default} _on)
  list(JOIN _opt_MISSING ", " _missing)
  if(NOT _source STREQUAL "DEFAULT")
    if(_on AND _opt_MISSING)
      message(FATAL_ERROR "${name}=ON needs ${_missing}: install what is missing, or "
                          "configure with -D${name}=OFF")
    endif()
    if(_source STREQUAL "USER_CACHE")
      unset(_LPV_TRACKER_AUTO_${name} CACHE)
    endif()
  else()
    if(_on AND _opt_MISSING)
      set(_on OFF)
      message(STATUS "lpv_tracker: ${name}=OFF: needs ${_missing}")
    endif()
    set(${name} ${_on} CACHE BOOL "${doc}" FORCE)
    set(_LPV_TRACKER_AUTO_${name} ${_on} CACHE INTERNAL "${name} as chosen from its default")
  endif()
  set(${name} ${_on} PARENT_SCOPE)
endfunction()
