# viscocrack_use_lammps_source(TARGET SRC): compile TARGET against the LAMMPS source folder
# SRC (<lammps>/src) of a LAMMPS built by hand or by a cluster's module, with its MPI.
#
# MPI comes from FindMPI (configure with -DCMAKE_CXX_COMPILER=mpicxx of the MPI that
# LAMMPS was built with); -DBUILD_MPI=OFF takes the STUBS headers of a serial LAMMPS.
# Only headers: the LAMMPS executable already links MPI.  Sets LAMMPS_VERSION_STR and
# LAMMPS_VERSION_INT (from SRC/version.h) in the caller's scope.
include(${CMAKE_CURRENT_LIST_DIR}/LammpsVersion.cmake)

function(viscocrack_use_lammps_source target src)
  if(NOT EXISTS "${src}/lammps.h" OR NOT EXISTS "${src}/version.h")
    message(FATAL_ERROR "LAMMPS_SOURCE_DIR=${src} is not a LAMMPS src/ folder "
                        "(no lammps.h or version.h there)")
  endif()
  file(STRINGS "${src}/version.h" _vline REGEX "LAMMPS_VERSION ")
  if(NOT _vline MATCHES "\"([0-9]+) ([A-Za-z]+) ([0-9]+)\"")
    message(FATAL_ERROR "viscocrack: cannot read the LAMMPS version from ${src}/version.h")
  endif()
  viscocrack_lammps_version(${CMAKE_MATCH_1} ${CMAKE_MATCH_2} ${CMAKE_MATCH_3})
  target_include_directories(${target} PRIVATE "${src}")
  find_package(MPI COMPONENTS CXX QUIET)
  option(BUILD_MPI "Build against MPI (must match the LAMMPS build)" ${MPI_FOUND})
  if(BUILD_MPI)
    find_package(MPI REQUIRED COMPONENTS CXX)
    target_include_directories(${target} PRIVATE ${MPI_CXX_INCLUDE_DIRS})
    target_compile_definitions(${target} PRIVATE MPICH_SKIP_MPICXX OMPI_SKIP_MPICXX)
    message(STATUS "viscocrack: LAMMPS source ${src}, MPI ${MPI_CXX_VERSION} (${MPI_CXX_COMPILER})")
  else()
    target_include_directories(${target} PRIVATE "${src}/STUBS")
    message(STATUS "viscocrack: LAMMPS source ${src}, no MPI (STUBS)")
  endif()
  set(LAMMPS_VERSION_STR "${LAMMPS_VERSION_STR}" PARENT_SCOPE)
  set(LAMMPS_VERSION_INT "${LAMMPS_VERSION_INT}" PARENT_SCOPE)
endfunction()
