# viscocrack: builds lammps_plugin/ into one LAMMPS plugin, viscocrackplugin.so.
#
# LAMMPS headers come from one of two places:
#   (a) default: the PyPI `lammps` wheel of the Python interpreter that runs the
#       build (pip install . does this).  The wheel's own CMake config points one
#       level too high and it ships no lammpsplugin.h, so we locate its headers
#       ourselves; MPI headers come from the PyPI `mpich` package it was built with.
#   (b) -DLAMMPS_SOURCE_DIR=/path/to/lammps/src: a LAMMPS source tree, for a LAMMPS
#       built by hand (cluster).  MPI is found with FindMPI (-DBUILD_MPI=OFF uses the
#       STUBS headers) and -DLAMMPS_SIZES=smallbig|bigbig must match that build.
cmake_minimum_required(VERSION 3.16)
project(viscocrack LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS src/ folder to build against (default: the PyPI wheel)")
set(LAMMPS_SIZES "smallbig" CACHE STRING "LAMMPS integer sizes of the target build: smallbig or bigbig")
set_property(CACHE LAMMPS_SIZES PROPERTY STRINGS smallbig bigbig)

set(_months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)

add_library(viscocrackplugin MODULE
  lammps_plugin/viscocrack_plugin.cpp
  lammps_plugin/bond_kelvin_break.cpp
  lammps_plugin/fix_kelvin_break_accounts.cpp
  lammps_plugin/fix_kelvin_break_events.cpp
  lammps_plugin/fix_kelvin_break_seed.cpp
  lammps_plugin/fix_kelvin_break_window.cpp
  lammps_plugin/fix_heun.cpp
  lammps_plugin/fix_kelvin_noise.cpp
  lammps_plugin/fix_nve_2d.cpp
  lammps_plugin/compute_kelvin_break.cpp)
# LAMMPS's autoloader only loads files whose names end in plugin.so, on every OS
set_target_properties(viscocrackplugin PROPERTIES PREFIX "" SUFFIX ".so")
target_include_directories(viscocrackplugin PRIVATE lammps_plugin)
# sqrt without the errno branch (nothing here reads errno): about 6 % on the bond loop
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang|Intel")
  target_compile_options(viscocrackplugin PRIVATE -fno-math-errno)
endif()
string(TOUPPER "${LAMMPS_SIZES}" _sizes)
target_compile_definitions(viscocrackplugin PRIVATE LAMMPS_${_sizes})
if(APPLE)
  target_link_options(viscocrackplugin PRIVATE "-Wl,-undefined,dynamic_lookup")
endif()

if(LAMMPS_SOURCE_DIR)
  # ---- (b) a LAMMPS source tree ------------------------------------------------
  if(NOT EXISTS "${LAMMPS_SOURCE_DIR}/lammps.h" OR NOT EXISTS "${LAMMPS_SOURCE_DIR}/version.h")
    message(FATAL_ERROR "LAMMPS_SOURCE_DIR=${LAMMPS_SOURCE_DIR} is not a LAMMPS src/ folder "
                        "(no lammps.h or version.h there)")
  endif()
  file(STRINGS "${LAMMPS_SOURCE_DIR}/version.h" _vline REGEX "LAMMPS_VERSION ")
  string(REGEX MATCH "\"([0-9]+) ([A-Za-z]+) ([0-9]+)\"" _m "${_vline}")
  set(_day ${CMAKE_MATCH_1})
  set(_mon ${CMAKE_MATCH_2})
  set(_year ${CMAKE_MATCH_3})
  list(FIND _months "${_mon}" _imon)
  math(EXPR _imon "${_imon} + 1")
  set(LAMMPS_VERSION_STR "${_day} ${_mon} ${_year}")
  target_include_directories(viscocrackplugin PRIVATE "${LAMMPS_SOURCE_DIR}")
  find_package(MPI COMPONENTS CXX QUIET)
  option(BUILD_MPI "Build against MPI (must match the LAMMPS build)" ${MPI_FOUND})
  if(BUILD_MPI)
    find_package(MPI REQUIRED COMPONENTS CXX)
    # headers only: the LAMMPS executable already links MPI
    target_include_directories(viscocrackplugin PRIVATE ${MPI_CXX_INCLUDE_DIRS})
    target_compile_definitions(viscocrackplugin PRIVATE MPICH_SKIP_MPICXX OMPI_SKIP_MPICXX)
  else()
    target_include_directories(viscocrackplugin PRIVATE "${LAMMPS_SOURCE_DIR}/STUBS")
  endif()
  set(LAMMPS_WHEEL_VERSION "")
else()
  # ---- (a) the PyPI wheel --------------------------------------------------------
  find_package(Python COMPONENTS Interpreter REQUIRED)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/lammps_plugin/find_wheel.py"
    OUTPUT_VARIABLE _found RESULT_VARIABLE _rc ERROR_VARIABLE _err
    OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "Could not find the PyPI lammps wheel and mpich headers with "
                        "${Python_EXECUTABLE}:\n${_err}\nInstall them (pip install lammps mpich) "
                        "or pass -DLAMMPS_SOURCE_DIR=<lammps>/src.")
  endif()
  string(REPLACE "\n" ";" _found "${_found}")
  list(GET _found 0 _lmp_inc)
  list(GET _found 1 LAMMPS_WHEEL_VERSION)
  list(GET _found 2 _mpi_inc)
  string(REPLACE "." ";" _v "${LAMMPS_WHEEL_VERSION}")
  list(GET _v 0 _year)
  list(GET _v 1 _imon)
  list(GET _v 2 _day)
  math(EXPR _i "${_imon} - 1")
  list(GET _months ${_i} _mon)
  set(LAMMPS_VERSION_STR "${_day} ${_mon} ${_year}")
  target_include_directories(viscocrackplugin PRIVATE "${_lmp_inc}" "${_mpi_inc}")
  target_compile_definitions(viscocrackplugin PRIVATE MPICH_SKIP_MPICXX)
  message(STATUS "viscocrack: LAMMPS wheel ${LAMMPS_WHEEL_VERSION}, headers ${_lmp_inc}, MPI ${_mpi_inc}")
endif()

if(_day LESS 10)
  set(_dd "0${_day}")
else()
  set(_dd "${_day}")
endif()
if(_imon LESS 10)
  set(_mm "0${_imon}")
else()
  set(_mm "${_imon}")
endif()
set(LAMMPS_VERSION_INT "${_year}${_mm}${_dd}")
message(STATUS "viscocrack: building for LAMMPS ${LAMMPS_VERSION_STR} (${LAMMPS_VERSION_INT}), sizes ${LAMMPS_SIZES}")
target_compile_definitions(viscocrackplugin PRIVATE
  VISCOCRACK_LAMMPS_VERSION_INT=${LAMMPS_VERSION_INT}
  VISCOCRACK_LAMMPS_VERSION_STR="${LAMMPS_VERSION_STR}")

if(SKBUILD)
  # pip install .: the plugin, the package's top-level module and the decks go into the wheel
  configure_file(lammps_plugin/package_init.py.in "${CMAKE_CURRENT_BINARY_DIR}/viscocrack/__init__.py" @ONLY)
  install(TARGETS viscocrackplugin LIBRARY DESTINATION viscocrack/plugins)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/viscocrack/__init__.py" DESTINATION viscocrack)
  install(DIRECTORY inputs/ DESTINATION viscocrack/inputs FILES_MATCHING PATTERN "in.*"
          PATTERN "*.toml")
else()
  include(GNUInstallDirs)
  install(TARGETS viscocrackplugin LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/lammps/plugins")
endif()
