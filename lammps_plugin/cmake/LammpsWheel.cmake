# viscocrack_use_lammps_wheel(TARGET): compile TARGET against the PyPI `lammps` wheel of
# Python_EXECUTABLE (pip install . does this).
#
# The wheel's own CMake config points one level too high and it ships no lammpsplugin.h,
# so find_wheel.py locates its headers; the MPI headers come from the PyPI `mpich`
# package it was built with.  Wheels up to 2024.8.29 use the old C++ string ABI
# (manylinux2014): TARGET gets the _GLIBCXX_USE_CXX11_ABI of the wheel's liblammps.
# Sets LAMMPS_WHEEL_VERSION (2025.7.22.4.0), LAMMPS_VERSION_STR, LAMMPS_VERSION_INT and
# LAMMPS_CXX11_ABI in the caller's scope.
include(${CMAKE_CURRENT_LIST_DIR}/LammpsVersion.cmake)
set(_VISCOCRACK_CMAKE_DIR "${CMAKE_CURRENT_LIST_DIR}")

function(viscocrack_use_lammps_wheel target)
  find_package(Python COMPONENTS Interpreter REQUIRED)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" "${_VISCOCRACK_CMAKE_DIR}/find_wheel.py"
    OUTPUT_VARIABLE _found RESULT_VARIABLE _rc ERROR_VARIABLE _err
    OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "Could not find the PyPI lammps wheel and mpich headers with "
                        "${Python_EXECUTABLE}:\n${_err}\nInstall them (pip install lammps mpich) "
                        "or pass -DLAMMPS_SOURCE_DIR=<lammps>/src.")
  endif()
  string(REPLACE "\n" ";" _found "${_found}")
  list(GET _found 0 _lmp_inc)
  list(GET _found 1 _wheel)
  list(GET _found 2 _mpi_inc)
  list(GET _found 3 _abi)
  string(REPLACE "." ";" _v "${_wheel}")
  list(GET _v 0 _year)
  list(GET _v 1 _mon)
  list(GET _v 2 _day)
  viscocrack_lammps_version(${_day} ${_mon} ${_year})
  target_include_directories(${target} PRIVATE "${_lmp_inc}" "${_mpi_inc}")
  target_compile_definitions(${target} PRIVATE MPICH_SKIP_MPICXX _GLIBCXX_USE_CXX11_ABI=${_abi})
  message(STATUS "viscocrack: LAMMPS wheel ${_wheel}, headers ${_lmp_inc}, MPI ${_mpi_inc}, "
                 "_GLIBCXX_USE_CXX11_ABI=${_abi}")
  set(LAMMPS_WHEEL_VERSION "${_wheel}" PARENT_SCOPE)
  set(LAMMPS_VERSION_STR "${LAMMPS_VERSION_STR}" PARENT_SCOPE)
  set(LAMMPS_VERSION_INT "${LAMMPS_VERSION_INT}" PARENT_SCOPE)
  set(LAMMPS_CXX11_ABI "${_abi}" PARENT_SCOPE)
endfunction()
