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
# fxc is found as FXC_EXECUTABLE (a cache variable; set it to use a particular fxc, e.g. a
# virtual environment's). Depfiles need CMake 3.20 with the Makefile generators (any
# supported version with Ninja); CMP0116 NEW (cmake_minimum_required(VERSION 3.20)) makes
# CMake rewrite their paths for Ninja.

if(NOT FXC_EXECUTABLE)
  find_program(FXC_EXECUTABLE fxc DOC "the fxc effect compiler")
endif()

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
        DEPENDS "${abs_src}"
        DEPFILE "${dir}.d"
        COMMENT "fxc ${lang} ${src}"
        VERBATIM)
      list(APPEND manifests "${manifest}")
    endforeach()
  endforeach()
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
