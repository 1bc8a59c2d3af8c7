# lagrange - equations of motion by Lagrange's equations, and their solution.
#
# Layout (files are globbed, so a new source or test is picked up by the
# next build without editing this file):
#   src/LAYER/*.c, *.h    the library lagrange_core, one folder per layer (docs/internals.md)
#   include/              the public API, the only header dir the program sees
#   cli/*.c               the program, built as <build dir>/lagrange
#   tests/unit/test_*.c   one executable and one CTest test per file
#   tests/cli/*.sh        run by CTest as `bash FILE` with LAGRANGE and SRCDIR set
#   fuzz/*.c              libFuzzer targets (LG_FUZZ=ON, Clang only)
#
# Build products: build/lagrange (the program), build/liblagrange_core.a (what
# the program, the tests and the benchmarks link), and for installation
# build/liblagrange.a and build/liblagrange.so (the same objects; the shared
# library exports only the LG_API functions of include/lagrange.h).
# `cmake --install` (or `make install PREFIX=... DESTDIR=...`) installs the
# program, the libraries, the header, lagrange.pc, the CMake package
# (find_package(lagrange)) and the man page: cmake/LagrangeInstall.cmake.
#
# Options: LG_WERROR (default ON when CI is set at first configure), LG_SANITIZE
# (ASan + UBSan, use a separate build dir), LG_BUILD_SHARED (build and install
# liblagrange.so, default ON), LG_BUILD_TESTS (default ON), LG_FUZZ (default OFF),
# LG_WITH_MPI (MPI in the program for `sweep`, default ON when MPI is found).

cmake_minimum_required(VERSION 3.18)

# The version has one source, the LAGRANGE_VERSION_* lines of the public
# header; CMake, lagrange.pc and lagrangeConfigVersion.cmake take it from there.
# A changed header re-runs the configure step, so a version bump reaches an
# existing build tree (the SONAME, lagrange.pc, the CMake package).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${CMAKE_CURRENT_SOURCE_DIR}/include/lagrange.h")
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/lagrange.h" lg_version_lines
     REGEX "^#define LAGRANGE_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
foreach(part MAJOR MINOR PATCH)
    string(REGEX MATCH "LAGRANGE_VERSION_${part} +([0-9]+)" lg_match "${lg_version_lines}")
    if(NOT lg_match)
        message(FATAL_ERROR "lagrange: no LAGRANGE_VERSION_${part} in include/lagrange.h")
    endif()
    set(lg_version_${part} "${CMAKE_MATCH_1}")
endforeach()

project(lagrange
    VERSION ${lg_version_MAJOR}.${lg_version_MINOR}.${lg_version_PATCH}
    DESCRIPTION "Equations of motion by Lagrange's equations, and their solution"
    LANGUAGES C)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)   # for clang-tidy and clangd

include(LagrangeCompilerFlags)
include(LagrangeDependencies)

option(LG_BUILD_SHARED "Build and install the shared library liblagrange.so" ON)
option(LG_BUILD_TESTS "Build the unit and command-line tests" ON)
option(LG_FUZZ "Build the libFuzzer targets in fuzz/ (needs Clang)" OFF)

# --- the library -------------------------------------------------------------
file(GLOB LG_LIBRARY_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*/*.c")
file(GLOB LG_LIBRARY_HEADERS CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/src/*/*.h" "${PROJECT_SOURCE_DIR}/src/*/*.inc" "${PROJECT_SOURCE_DIR}/include/*.h"
     "${PROJECT_SOURCE_DIR}/include/*/*.h")
if(NOT LG_LIBRARY_SOURCES)
    message(FATAL_ERROR "lagrange: no library sources in ${PROJECT_SOURCE_DIR}/src/*/*.c")
endif()

# The sources are compiled once, into an object library, so the static
# libraries and the shared library are the same code. Symbols are hidden by
# default: only what the public header marks LG_API is visible from
# liblagrange.so (tests/cli/install.sh checks with nm -D).
add_library(lagrange_objects OBJECT ${LG_LIBRARY_SOURCES} ${LG_LIBRARY_HEADERS})
target_include_directories(lagrange_objects
    PUBLIC "${PROJECT_SOURCE_DIR}/include"
    PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_definitions(lagrange_objects PRIVATE LG_BUILDING_LIBRARY)
target_link_libraries(lagrange_objects PRIVATE lg_build_flags lg::lapack lg::sundials)
set_target_properties(lagrange_objects PROPERTIES
    C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ${LG_BUILD_SHARED})

# CMAKE_DL_LIBS: dlopen, for `simulate --jit` (src/exec/jit.c).
set(LG_LINK_DEPENDENCIES lg::lapack lg::sundials ${LG_MATH_LIBRARY} ${CMAKE_DL_LIBS})

add_library(lagrange_core STATIC $<TARGET_OBJECTS:lagrange_objects>)
target_include_directories(lagrange_core PUBLIC "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(lagrange_core PRIVATE lg_build_flags ${LG_LINK_DEPENDENCIES})

# --- the program -------------------------------------------------------------
# Built on the public header alone: it gets include/ through lagrange_core,
# never src/.
file(GLOB LG_CLI_SOURCES CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/cli/*.c" "${PROJECT_SOURCE_DIR}/cli/*.h")
if(NOT LG_CLI_SOURCES)
    message(FATAL_ERROR "lagrange: no program sources in ${PROJECT_SOURCE_DIR}/cli/*.c")
endif()
add_executable(lagrange ${LG_CLI_SOURCES})
target_link_libraries(lagrange PRIVATE lg_build_flags lagrange_core Threads::Threads)
if(LG_WITH_MPI)   # `sweep` under mpirun (cli/sweep_mpi.c); never the library
    # MPI's headers only: the library is loaded (dlopen) when a sweep runs
    # under mpirun, so that no other run pays its start-up (cli/sweep_mpi.c)
    list(GET MPI_C_LIBRARIES 0 LG_MPI_LIBRARY)
    target_include_directories(lagrange PRIVATE ${MPI_C_INCLUDE_DIRS})
    target_link_libraries(lagrange PRIVATE ${CMAKE_DL_LIBS})
    target_compile_definitions(lagrange PRIVATE LG_WITH_MPI=1
                               LG_MPI_LIBRARY="${LG_MPI_LIBRARY}")
endif()
set_target_properties(lagrange PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")   # build/lagrange exactly

# --- installed libraries, package files, install rules -----------------------
include(LagrangeInstall)

# --- tests -------------------------------------------------------------------
if(LG_BUILD_TESTS)
    enable_testing()
    include(LagrangeTests)
endif()

# --- fuzz targets ------------------------------------------------------------
if(LG_FUZZ)
    include(LagrangeFuzz)
endif()
