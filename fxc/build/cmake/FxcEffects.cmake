# FxcEffects.cmake: compile HLSL .fx effects with fxc as part of a CMake build.
#
#   execute_process(COMMAND fxc --cmake-dir OUTPUT_VARIABLE FXC_CMAKE_DIR
#                   OUTPUT_STRIP_TRAILING_WHITESPACE)
#   list(APPEND CMAKE_MODULE_PATH "${FXC_CMAKE_DIR}")
#   include(FxcEffects)
#   fxc_add_effects(TARGET shaders
#                   SOURCES fx/water.fx fx/sky.fx
#                   TARGETS glsl330 spirv
#                   OUTPUT_DIR ${CMAKE_BINARY_DIR}/shaders
#                   INCLUDE_DIRS fx/include
#                   DEFINES QUALITY=2 USE_FOG
#                   [TECHNIQUES Main ...]        # default: every technique
#                   [OPTIONS ...]                # more fxc compile arguments
#                   [SERVER])                    # compile through a warm `fxc server`
#
# Each (effect, target) is one add_custom_command writing
# OUTPUT_DIR/<target>/<effect name>/ (one file per pass and stage, and manifest.json, the
# command's OUTPUT) with a depfile (DEPFILE), so editing any file an effect includes rebuilds
# exactly the effects that include it. fxc rewrites an output only when its bytes change, and
# the Ninja generator re-stats custom command outputs, so unchanged shaders do not cascade.
# The custom target TARGET (built by ALL) depends on every manifest; its property
# FXC_MANIFESTS lists them, FXC_OUTPUT_DIR is OUTPUT_DIR.
#
# SERVER: the target first runs `fxc server start -q` (the custom target fxc_server, made once
# per project), and its compile commands are ordered after it, so each `fxc compile` hands its
# command line to that warm server instead of starting the compiler afresh (same outputs and
# exit status; README "Compile server"). The server outlives the build until its idle timeout
# (15 minutes) or `fxc server stop`. fxc_server is always out of date: with SERVER, ninja runs
# that one step on every build (a few tens of milliseconds when the server already runs).
# Without SERVER nothing starts a server, but a compile still uses one the user started
# (`fxc server start && ninja`) for the same fxc and environment.
#
# Every compile command depends on the fxc executable itself (FXC_EXECUTABLE, pip's console
# script or the native client `make setup` builds): reinstalling or upgrading fxc rewrites
# it, so the next build compiles everything again (cheap where the outputs did not change:
# fxc's cache, and files rewritten only when their bytes change). An edit to the sources of
# an editable install does not touch it: `ninja` does not see it (the cache does).
#
# Dropped outputs: each configure records the folders every fxc_add_effects() call of the
# build writes (a global property, gathered as the calls run, in any directory), and at the
# end of the top-level CMakeLists.txt (cmake_language(DEFER), scheduled when this module is
# first included) compares them with the previous configure's record (the cache variable
# FXC_EFFECTS_OUTPUT_DIRS, then replaced). A folder the previous configure had and this one
# does not (a target dropped from TARGETS, an effect from SOURCES, another OUTPUT_DIR, a
# TARGET renamed with the default OUTPUT_DIR, a whole fxc_add_effects() call removed, or the
# add_subdirectory() that made it) loses what fxc wrote there: the files its manifest.json
# lists (fxc/build/outputs.py listed_outputs: only a manifest whose generator is fxc, only
# plain file names), the manifest and the depfile this module named, then the folder, the
# target's folder and the OUTPUT_DIR above them (the record's OUTPUT_DIR/<target>/<effect>;
# the default OUTPUT_DIR, build/<TARGET>, is fxc's own) if that emptied them, each only when
# empty. A file fxc did not write stays, and with it its folders. Needs CMake 3.19 (cmake_language(DEFER); string(JSON) reads the manifest): older
# ones remove nothing. A configure that stops on an error keeps the previous record. A
# project that drops include(FxcEffects) with its last call runs none of this: the outputs
# of those calls stay.
#
# fxc is found as FXC_EXECUTABLE (a cache variable; set it to use a particular fxc, e.g. a
# virtual environment's). Depfiles need CMake 3.20 with the Makefile generators (any
# supported version with Ninja); CMP0116 NEW (cmake_minimum_required(VERSION 3.20)) makes
# CMake rewrite their paths for Ninja.

if(NOT FXC_EXECUTABLE)
  find_program(FXC_EXECUTABLE fxc DOC "the fxc effect compiler")
endif()

# Once per configure, however often and wherever the module is included: the comparison of
# this configure's folders with the previous one's, after every call (the header says why).
get_property(_fxc_deferred GLOBAL PROPERTY _FXC_EFFECTS_DEFERRED)
if(NOT _fxc_deferred AND NOT CMAKE_VERSION VERSION_LESS 3.19)
  set_property(GLOBAL PROPERTY _FXC_EFFECTS_DEFERRED TRUE)
  set_property(GLOBAL PROPERTY FXC_EFFECTS_OUTPUT_DIRS "")
  cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _fxc_remove_dropped_outputs)
endif()
unset(_fxc_deferred)

# What fxc_add_effects wrote into DIR when it is no longer one of its outputs (the header
# says which files: this mirrors fxc/build/outputs.py listed_outputs and remove_stale).
function(_fxc_remove_outputs dir)
  set(manifest "${dir}/manifest.json")
  if(EXISTS "${manifest}" AND NOT IS_DIRECTORY "${manifest}")
    file(READ "${manifest}" text)
    string(JSON generator ERROR_VARIABLE err GET "${text}" generator)
    if(NOT err AND generator STREQUAL "fxc")
      string(JSON n ERROR_VARIABLE err LENGTH "${text}" files)
      if(NOT err AND n GREATER 0)
        math(EXPR last "${n} - 1")
        foreach(i RANGE ${last})
          string(JSON name ERROR_VARIABLE err GET "${text}" files ${i})
          if(err OR name STREQUAL "" OR name STREQUAL "." OR name STREQUAL ".."
             OR name STREQUAL "manifest.json" OR name MATCHES "[/\\;]")
            continue()
          endif()
          set(path "${dir}/${name}")
          if(EXISTS "${path}" AND NOT IS_DIRECTORY "${path}" AND NOT IS_SYMLINK "${path}")
            file(REMOVE "${path}")
          endif()
        endforeach()
      endif()
      if(NOT err)
        file(REMOVE "${manifest}")
      endif()
    endif()
  endif()
  file(REMOVE "${dir}.d")
  foreach(folder IN ITEMS "${dir}" "${dir}/.." "${dir}/../..")
    get_filename_component(folder "${folder}" ABSOLUTE)
    file(GLOB left LIST_DIRECTORIES true "${folder}/*" "${folder}/.*")
    if(IS_DIRECTORY "${folder}" AND NOT left)
      file(REMOVE_RECURSE "${folder}")     # empty: nothing of anyone's in it
    endif()
  endforeach()
endfunction()

# At the end of the configure: what the previous one's calls wrote and no call of this one
# writes is removed, then this configure's folders are the record.
function(_fxc_remove_dropped_outputs)
  get_property(dirs GLOBAL PROPERTY FXC_EFFECTS_OUTPUT_DIRS)
  set(previous "$CACHE{FXC_EFFECTS_OUTPUT_DIRS}")
  # the module before this record kept one cache variable per TARGET: read once, then gone
  get_cmake_property(cached CACHE_VARIABLES)
  foreach(var IN LISTS cached)
    if(var MATCHES "^FXC_EFFECTS_OUTPUT_DIRS_")
      list(APPEND previous $CACHE{${var}})
      unset(${var} CACHE)
    endif()
  endforeach()
  list(REMOVE_DUPLICATES previous)
  foreach(old IN LISTS previous)
    list(FIND dirs "${old}" at)     # not IN_LIST: that needs policy CMP0057 of the caller
    if(at EQUAL -1)
      _fxc_remove_outputs("${old}")
    endif()
  endforeach()
  set(FXC_EFFECTS_OUTPUT_DIRS "${dirs}" CACHE INTERNAL
      "the folders the fxc_add_effects() calls of this build write")
endfunction()

function(fxc_add_effects)
  cmake_parse_arguments(PARSE_ARGV 0 FXC "SERVER" "TARGET;OUTPUT_DIR"
                        "SOURCES;TARGETS;INCLUDE_DIRS;DEFINES;TECHNIQUES;OPTIONS")
  if(NOT FXC_TARGET)
    message(FATAL_ERROR "fxc_add_effects: TARGET <name> is required")
  endif()
  if(NOT FXC_SOURCES)
    message(FATAL_ERROR "fxc_add_effects(${FXC_TARGET}): SOURCES is empty")
  endif()
  if(NOT FXC_EXECUTABLE)
    message(FATAL_ERROR "fxc_add_effects: fxc not found; install it (pip install fxc) or set "
                        "FXC_EXECUTABLE")
  endif()
  # the file itself, for DEPENDS (FXC_EXECUTABLE may be a name on PATH)
  get_filename_component(fxc_program "${FXC_EXECUTABLE}" PROGRAM)
  if(NOT EXISTS "${fxc_program}" OR IS_DIRECTORY "${fxc_program}")
    message(FATAL_ERROR "fxc_add_effects: FXC_EXECUTABLE '${FXC_EXECUTABLE}' is not a file")
  endif()
  # Each of TARGETS is one of fxc's targets, refused here at configure time (it failed only
  # at ninja time, E0707, after the other compiles ran): fxc itself says which are not, with
  # the choices (`fxc --targets NAME...`: its own list, not a copy of it in this file, and
  # the wording of pybuild's [tool.fxc] targets); names confirmed are not asked again in one
  # configure, so a build asks once.
  get_property(known GLOBAL PROPERTY _FXC_KNOWN_TARGETS)
  set(ask "")
  foreach(lang IN LISTS FXC_TARGETS)
    list(FIND known "${lang}" at)
    if(at EQUAL -1)
      list(APPEND ask "${lang}")
    endif()
  endforeach()
  if(ask)
    execute_process(COMMAND "${FXC_EXECUTABLE}" --targets ${ask}
                    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err
                    ERROR_STRIP_TRAILING_WHITESPACE)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "fxc_add_effects(${FXC_TARGET}): ${err}")
    endif()
    set_property(GLOBAL APPEND PROPERTY _FXC_KNOWN_TARGETS ${ask})
  endif()
  if(NOT FXC_TARGETS)
    set(FXC_TARGETS glsl330)
  endif()
  if(NOT FXC_OUTPUT_DIR)
    set(FXC_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/${FXC_TARGET}")
  endif()
  get_filename_component(out_root "${FXC_OUTPUT_DIR}" ABSOLUTE
                         BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")

  set(common "")
  foreach(dir IN LISTS FXC_INCLUDE_DIRS)
    get_filename_component(abs_dir "${dir}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND common -I "${abs_dir}")
  endforeach()
  foreach(def IN LISTS FXC_DEFINES)
    list(APPEND common -D "${def}")
  endforeach()
  if(FXC_TECHNIQUES)
    foreach(tech IN LISTS FXC_TECHNIQUES)
      list(APPEND common -t "${tech}")
    endforeach()
  else()
    list(APPEND common --all)
  endif()

  set(manifests "")
  set(dirs "")
  set(seen_names "")
  foreach(src IN LISTS FXC_SOURCES)
    get_filename_component(abs_src "${src}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    get_filename_component(name "${src}" NAME_WE)
    # Outputs are named by the effect's file name: two sources of one name would write one
    # folder (CMake's own error names only a '.rule' file, not the sources).
    list(FIND seen_names "${name}" at)
    if(NOT at EQUAL -1)
      list(GET FXC_SOURCES ${at} first)
      message(FATAL_ERROR "fxc_add_effects(${FXC_TARGET}): ${first} and ${src} would both "
                          "write ${out_root}/<target>/${name}: rename one, or give each its "
                          "own fxc_add_effects() with another OUTPUT_DIR")
    endif()
    list(APPEND seen_names "${name}")
    foreach(lang IN LISTS FXC_TARGETS)
      set(dir "${out_root}/${lang}/${name}")
      set(manifest "${dir}/manifest.json")
      add_custom_command(
        OUTPUT "${manifest}"
        COMMAND "${FXC_EXECUTABLE}" compile "${abs_src}" -T "${lang}" -o "${dir}"
                --depfile "${dir}.d" -q ${common} ${FXC_OPTIONS}
        DEPENDS "${abs_src}" "${fxc_program}"
        DEPFILE "${dir}.d"
        COMMENT "fxc ${lang} ${src}"
        VERBATIM)
      list(APPEND manifests "${manifest}")
      list(APPEND dirs "${dir}")
    endforeach()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY FXC_EFFECTS_OUTPUT_DIRS ${dirs})   # the header says why
  add_custom_target(${FXC_TARGET} ALL DEPENDS ${manifests})
  if(FXC_SERVER)
    if(NOT TARGET fxc_server)
      add_custom_target(fxc_server COMMAND "${FXC_EXECUTABLE}" server start -q
                        COMMENT "fxc server start" VERBATIM)
    endif()
    add_dependencies(${FXC_TARGET} fxc_server)
  endif()
  set_property(TARGET ${FXC_TARGET} PROPERTY FXC_MANIFESTS "${manifests}")
  set_property(TARGET ${FXC_TARGET} PROPERTY FXC_OUTPUT_DIR "${out_root}")
endfunction()
