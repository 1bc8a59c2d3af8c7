# The API example built against an installed lagrange:
#   cmake -S examples/api -B build-example -DCMAKE_PREFIX_PATH=/usr/local
#   cmake --build build-example && build-example/pendulum
# LAGRANGE_TARGET picks the library: lagrange::lagrange (shared when
# installed, the default) or lagrange::lagrange_static.
cmake_minimum_required(VERSION 3.18)
project(lagrange_api_example LANGUAGES C)

find_package(lagrange 0.3 REQUIRED)
set(LAGRANGE_TARGET lagrange::lagrange CACHE STRING "the lagrange target to link")

add_executable(pendulum pendulum.c)
target_link_libraries(pendulum PRIVATE ${LAGRANGE_TARGET} m)
