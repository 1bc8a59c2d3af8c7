# LagrangeInstall.cmake - the installed libraries, lagrange.pc, the CMake
# package and the install rules.
#
# Installed (GNUInstallDirs layout under CMAKE_INSTALL_PREFIX):
#   bin/lagrange                          the program
#   include/lagrange.h                    the public API (the only header)
#   lib/liblagrange.so.X.Y.Z, .so.SONAME, .so   (LG_BUILD_SHARED)
#   lib/liblagrange.a
#   lib/pkgconfig/lagrange.pc             relocatable (prefix from ${pcfiledir})
#   lib/cmake/lagrange/                   lagrangeConfig.cmake, ...ConfigVersion.cmake,
#                                         lagrangeTargets*.cmake
#   share/man/man1/lagrange.1
#   share/doc/lagrange/                   README.md, CHANGELOG.md, docs/*.md
#
# SONAME: semantic versioning allows any change while MAJOR is 0, so a 0.x
# library is named by MAJOR.MINOR (liblagrange.so.0.3) and from 1.0 on by
# MAJOR alone (liblagrange.so.1).
#
# The static library's own link dependencies (SUNDIALS, libm, libdl; LAPACKE
# and OpenBLAS are loaded with dlopen at run time, see src/num/lapack_load.c) are
# written into the exported target and lagrange.pc as plain library names,
# so that both stay valid wherever the package is installed.

include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(LG_SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
else()
    set(LG_SOVERSION "${PROJECT_VERSION_MAJOR}")
endif()

# What a consumer of the static library must link, as -l names: read from
# the libraries the build links (LG_LINK_DEPENDENCIES and the imported
# targets in it), so the list follows LagrangeDependencies.cmake.
function(lg_link_names out)
    set(names "")
    set(queue ${ARGN})
    while(queue)
        list(POP_FRONT queue item)
        if(TARGET ${item})
            get_target_property(libs ${item} INTERFACE_LINK_LIBRARIES)
            if(libs)
                list(PREPEND queue ${libs})     # depth first: keep the link order
            endif()
        elseif(item MATCHES "^-l(.+)$")
            list(APPEND names "${CMAKE_MATCH_1}")
        elseif(IS_ABSOLUTE "${item}")
            get_filename_component(base "${item}" NAME_WE)
            string(REGEX REPLACE "^lib" "" base "${base}")
            list(APPEND names "${base}")
        elseif(item)
            list(APPEND names "${item}")
        endif()
    endwhile()
    # a library named twice stays at its last place, after all that need it
    list(REVERSE names)
    list(REMOVE_DUPLICATES names)
    list(REVERSE names)
    set(${out} "${names}" PARENT_SCOPE)
endfunction()
lg_link_names(LG_INSTALLED_LINK_NAMES ${LG_LINK_DEPENDENCIES})

# Links the build tree's dependency targets while building, and the plain
# names once installed.
function(lg_link_installable target)
    target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:lg_build_flags>)
    foreach(dep IN LISTS LG_LINK_DEPENDENCIES)
        target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:${dep}>)
    endforeach()
    foreach(name IN LISTS LG_INSTALLED_LINK_NAMES)
        target_link_libraries(${target} PRIVATE $<INSTALL_INTERFACE:${name}>)
    endforeach()
    target_include_directories(${target} PUBLIC
        $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

# --- the libraries -----------------------------------------------------------
add_library(lagrange_static STATIC $<TARGET_OBJECTS:lagrange_objects>)
lg_link_installable(lagrange_static)
set_target_properties(lagrange_static PROPERTIES
    OUTPUT_NAME lagrange
    EXPORT_NAME lagrange_static
    ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
set(lg_installed_targets lagrange_static)

if(LG_BUILD_SHARED)
    add_library(lagrange_shared SHARED $<TARGET_OBJECTS:lagrange_objects>)
    lg_link_installable(lagrange_shared)
    set_target_properties(lagrange_shared PROPERTIES
        OUTPUT_NAME lagrange
        EXPORT_NAME lagrange_shared
        VERSION ${PROJECT_VERSION}
        SOVERSION ${LG_SOVERSION}
        LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}"
        # no undefined symbols left for the program that loads it to supply
        LINK_OPTIONS "LINKER:--no-undefined")
    list(APPEND lg_installed_targets lagrange_shared)
endif()

# --- install rules -------------------------------------------------------------
install(TARGETS lagrange RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${lg_installed_targets} EXPORT lagrangeTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_SOURCE_DIR}/include/lagrange.h"
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_SOURCE_DIR}/docs/lagrange.1"
    DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
file(GLOB lg_doc_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/*.md")
install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/CHANGELOG.md"
    ${lg_doc_files}
    DESTINATION ${CMAKE_INSTALL_DOCDIR})

# --- pkg-config ----------------------------------------------------------------------
# prefix is found from the .pc file's own place, so the file works from a
# DESTDIR staging tree as well as from the final prefix.
file(RELATIVE_PATH LG_PC_TO_PREFIX
     "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" LG_PC_TO_PREFIX "${LG_PC_TO_PREFIX}")
set(LG_PC_LIBS_PRIVATE "")
foreach(name IN LISTS LG_INSTALLED_LINK_NAMES)
    string(APPEND LG_PC_LIBS_PRIVATE " -l${name}")
endforeach()
string(STRIP "${LG_PC_LIBS_PRIVATE}" LG_PC_LIBS_PRIVATE)
configure_file("${PROJECT_SOURCE_DIR}/cmake/lagrange.pc.in"
               "${PROJECT_BINARY_DIR}/lagrange.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/lagrange.pc"
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# --- CMake package: find_package(lagrange) -----------------------------------------
set(LG_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lagrange)
install(EXPORT lagrangeTargets
    NAMESPACE lagrange::
    DESTINATION ${LG_CMAKE_PACKAGE_DIR})
configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/cmake/lagrangeConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/lagrangeConfig.cmake"
    INSTALL_DESTINATION ${LG_CMAKE_PACKAGE_DIR}
    PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
# 0.x releases are compatible only within one MINOR (see the SONAME above).
if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(lg_compatibility SameMinorVersion)
else()
    set(lg_compatibility SameMajorVersion)
endif()
write_basic_package_version_file(
    "${PROJECT_BINARY_DIR}/lagrangeConfigVersion.cmake"
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY ${lg_compatibility})
install(FILES
    "${PROJECT_BINARY_DIR}/lagrangeConfig.cmake"
    "${PROJECT_BINARY_DIR}/lagrangeConfigVersion.cmake"
    DESTINATION ${LG_CMAKE_PACKAGE_DIR})
