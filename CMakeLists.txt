cmake_minimum_required(VERSION 3.22)
project(cadapt VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Composite adaptive control of robot manipulators with online friction estimation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CADAPT_BUILD_TESTS "Build the test suite" ON)
option(CADAPT_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ON)
option(CADAPT_WERROR "Treat warnings as errors" OFF)
option(CADAPT_WITH_MUJOCO "Build the MuJoCo plant backend if find_package(mujoco) finds it" ON)
option(CADAPT_WITH_COMEDI "Build the Comedi hardware interface if pkg-config finds comedilib" ON)
option(CADAPT_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(CADAPT_BUILD_PYTHON "Build the Python module if pybind11 and Python 3 are found" ON)
set(CADAPT_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(CADAPT_BUILD_FUZZ)
  # Coverage instrumentation for every target, so the fuzzer sees the library's branches.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CADAPT_SANITIZE)
  add_compile_options(-fsanitize=${CADAPT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CADAPT_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

find_package(Threads REQUIRED)

# The MuJoCo plant backend (plant.backend: mujoco), or a stub that says it is missing.
set(CADAPT_HAS_MUJOCO OFF)
if(CADAPT_WITH_MUJOCO)
  find_package(mujoco QUIET)
endif()
if(TARGET mujoco::mujoco)
  # Debian's mujocoTargets.cmake lists /usr/include/libqhull_r/ (from libqhull-dev), which
  # cadapt does not need: keep only the include folders that exist.
  get_target_property(_mujoco_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_mujoco_inc_found "")
  foreach(_dir IN LISTS _mujoco_inc)
    if(EXISTS "${_dir}")
      list(APPEND _mujoco_inc_found "${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_inc_found}")
  set(CADAPT_HAS_MUJOCO ON)
  message(STATUS "MuJoCo ${mujoco_VERSION} found: plant.backend: mujoco is available")
else()
  message(STATUS "MuJoCo not found or off: plant.backend: mujoco will report that it is missing")
endif()

# Comedi (the paper's DAQ): the real seam only when comedilib is found.
set(COMEDI_FOUND OFF)
if(CADAPT_WITH_COMEDI)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(COMEDI QUIET comedilib)
  endif()
endif()
if(COMEDI_FOUND)
  message(STATUS "comedilib ${COMEDI_VERSION}: cadapt run --hardware comedi enabled")
else()
  message(STATUS "comedilib not found or off: cadapt run --hardware comedi disabled")
endif()

# The Python module (python/): Debian's /usr/bin/python3 is the default interpreter (its numpy
# and pytest are the ones the tests use), whatever python3 comes first on PATH; set
# -DPython_EXECUTABLE=... for another one.
set(CADAPT_HAS_PYTHON OFF)
if(CADAPT_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module")
  endif()
  find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(CADAPT_HAS_PYTHON ON)
    message(STATUS "Python module: ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")
  else()
    message(STATUS "Python 3 (interpreter, headers) or pybind11 not found: no Python module")
  endif()
endif()
# For scripts/run-paper.sh: whether the target cadapt_python exists in this build folder.
set(CADAPT_HAS_PYTHON_MODULE ${CADAPT_HAS_PYTHON} CACHE INTERNAL "cadapt_python is a target")

# NLopt (Debian libnlopt-dev): the optimizer of `cadapt excite`; without it excite says so.
option(CADAPT_WITH_NLOPT "Build cadapt excite with NLopt if find_package(NLopt) finds it" ON)
set(CADAPT_HAS_NLOPT OFF)
if(CADAPT_WITH_NLOPT)
  find_package(NLopt CONFIG QUIET)
endif()
if(TARGET NLopt::nlopt)
  set(CADAPT_HAS_NLOPT ON)
  message(STATUS "NLopt ${NLopt_VERSION} found: cadapt excite is available")
else()
  message(STATUS "NLopt not found or off (libnlopt-dev): cadapt excite will report that it is missing")
endif()

# Ipopt (Debian coinor-libipopt-dev, through pkg-config): the solver of `cadapt identify
# --feasible`; without it the feasible fit says so.
option(CADAPT_WITH_IPOPT "Build cadapt identify --feasible with Ipopt if pkg-config finds it" ON)
set(CADAPT_HAS_IPOPT OFF)
if(CADAPT_WITH_IPOPT)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(IPOPT QUIET IMPORTED_TARGET GLOBAL ipopt)
  endif()
endif()
if(TARGET PkgConfig::IPOPT)
  set(CADAPT_HAS_IPOPT ON)
  message(STATUS "Ipopt ${IPOPT_VERSION} found: cadapt identify --feasible is available")
else()
  message(STATUS "Ipopt not found or off (coinor-libipopt-dev): identify --feasible will report that it is missing")
endif()

# Warnings in one place.
add_library(cadapt_warnings INTERFACE)
target_compile_options(cadapt_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${CADAPT_WERROR}>:-Werror>)

# The library, one target per layer (README, Layout): each links only what its layer needs.
# cadapt_library(<layer> <source>... [DEPS <target>...] [PRIVATE_DEPS <target>...]) builds
# src/<layer>/ into cadapt_<layer> (exported as cadapt::<layer>).
function(cadapt_library layer)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  set(target cadapt_${layer})
  add_library(${target} STATIC ${ARG_UNPARSED_ARGUMENTS})
  add_library(cadapt::${layer} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the layers' internal headers: "control/law_steps.hpp"
  target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} cadapt_warnings)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${layer})
  set_property(GLOBAL APPEND PROPERTY CADAPT_LAYERS ${target})
endfunction()

add_subdirectory(src/model)    # robot models, friction models, regressors: Eigen only
add_subdirectory(src/control)  # the paper's law, baselines, swapping filter, trajectories, sensors
add_subdirectory(src/safety)   # the supervisor
add_subdirectory(src/sim)      # plants, faults, the closed loop, its monitors; MuJoCo
add_subdirectory(src/io)       # CSV log, metrics.json, output folders, figures, comparison report
add_subdirectory(src/rt)       # the real-time loop, hardware interfaces, UDP, Comedi
add_subdirectory(src/config)   # configuration, building a run from it (yaml-cpp)
add_subdirectory(src/experiment)  # a configuration run into a results folder; compare
add_subdirectory(src/ident)    # identification from logs, exciting trajectories

# Everything, for a user who wants all of it: cadapt::cadapt.
get_property(CADAPT_LAYERS GLOBAL PROPERTY CADAPT_LAYERS)
add_library(cadapt INTERFACE)
add_library(cadapt::cadapt ALIAS cadapt)
target_link_libraries(cadapt INTERFACE ${CADAPT_LAYERS})

# The command-line program (uses the library like any user).
add_executable(cadapt_cli apps/cadapt/main.cpp apps/cadapt/signals.cpp
  apps/cadapt/simulate_cmd.cpp apps/cadapt/inspect_cmd.cpp apps/cadapt/compare_cmd.cpp
  apps/cadapt/run_cmd.cpp apps/cadapt/model_cmd.cpp apps/cadapt/identify_cmd.cpp
  apps/cadapt/excite_cmd.cpp apps/cadapt/preview_cmd.cpp apps/cadapt/progress.cpp
  apps/cadapt/sweep_cmd.cpp)
set_target_properties(cadapt_cli PROPERTIES OUTPUT_NAME cadapt)
target_link_libraries(cadapt_cli PRIVATE cadapt fmt::fmt CLI11::CLI11 cadapt_warnings)
target_compile_definitions(cadapt_cli PRIVATE
  CADAPT_VERSION="${PROJECT_VERSION}"
  CADAPT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# `cadapt sweep --scheduler` runs `python3 -m cadapt sweep` with the interpreter the module is
# built for, the build tree's module first on its path (only this file sees them).
if(Python_EXECUTABLE)
  set_source_files_properties(apps/cadapt/sweep_cmd.cpp PROPERTIES COMPILE_DEFINITIONS
    "CADAPT_PYTHON=\"${Python_EXECUTABLE}\";CADAPT_PYTHON_DIR=\"${PROJECT_BINARY_DIR}/python\"")
endif()

add_subdirectory(tools)  # arm_survey: the derived defaults on random arms (docs/arms.md)

if(CADAPT_HAS_PYTHON)
  add_subdirectory(python)
endif()

if(CADAPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CADAPT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(CADAPT_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

# Installation with an exported package (find_package(cadapt) in a consumer).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS cadapt ${CADAPT_LAYERS} cadapt_warnings EXPORT cadaptTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS cadapt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cadapt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cadaptTargets NAMESPACE cadapt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cadapt)
configure_package_config_file(cmake/cadaptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cadaptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cadapt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cadaptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cadaptConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cadaptConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cadapt)
