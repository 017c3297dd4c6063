# viscocrack: builds lammps_plugin/ into one LAMMPS plugin, viscocrackplugin.so.
#
# LAMMPS headers come from one of two places (lammps_plugin/cmake/):
#   (a) default: the PyPI `lammps` wheel of the Python interpreter that runs the
#       build (pip install . does this): LammpsWheel.cmake.
#   (b) -DLAMMPS_SOURCE_DIR=/path/to/lammps/src: a LAMMPS source tree, for a LAMMPS
#       built by hand or a cluster's module (docs/cluster.md): LammpsSourceTree.cmake.
#       MPI is found with FindMPI (-DBUILD_MPI=OFF uses the STUBS headers) and
#       -DLAMMPS_SIZES=smallbig|bigbig must match that build.
# The same sources build against LAMMPS 29 Sep 2021 ... 22 Jul 2025; the differences of
# the C++ API are in lammps_plugin/viscocrack_compat.h.  To compile the styles into
# LAMMPS instead (no PLUGIN package), see lammps_plugin/package/.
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

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/lammps_plugin/cmake")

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
  include(LammpsSourceTree)
  viscocrack_use_lammps_source(viscocrackplugin "${LAMMPS_SOURCE_DIR}")
  set(LAMMPS_WHEEL_VERSION "")
else()
  include(LammpsWheel)
  viscocrack_use_lammps_wheel(viscocrackplugin)
endif()

message(STATUS "viscocrack: building for LAMMPS ${LAMMPS_VERSION_STR} (${LAMMPS_VERSION_INT}), sizes ${LAMMPS_SIZES}")
target_compile_definitions(viscocrackplugin PRIVATE
  VISCOCRACK_LAMMPS_VERSION_INT=${LAMMPS_VERSION_INT}
  VISCOCRACK_LAMMPS_VERSION_STR="${LAMMPS_VERSION_STR}")

# the analysis's parser of dump frames (analysis/dump2d.py loads it with ctypes; it reads
# them with numpy's loadtxt, 6 times slower, when this library is missing)
add_library(viscocrack_dumpparse MODULE analysis/native/dumpparse.cpp)
set_target_properties(viscocrack_dumpparse PROPERTIES PREFIX "" OUTPUT_NAME "dumpparse"
  SUFFIX ".so")

if(SKBUILD)
  # pip install .: the plugin, the dump parser, the package's top-level module and the
  # decks go into the wheel
  # (in a folder that is no Python package: the .so is not an extension module)
  install(TARGETS viscocrack_dumpparse LIBRARY DESTINATION viscocrack/native)
  configure_file(lammps_plugin/package_init.py.in "${CMAKE_CURRENT_BINARY_DIR}/viscocrack/__init__.py" @ONLY)
  install(TARGETS viscocrackplugin LIBRARY DESTINATION viscocrack/plugins)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/viscocrack/__init__.py" DESTINATION viscocrack)
  install(DIRECTORY inputs/ DESTINATION viscocrack/inputs FILES_MATCHING PATTERN "in.*"
          PATTERN "*.toml")
else()
  include(GNUInstallDirs)
  install(TARGETS viscocrackplugin LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/lammps/plugins")
endif()
