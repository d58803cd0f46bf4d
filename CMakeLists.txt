cmake_minimum_required(VERSION 3.22)
project(uavrhc VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "UAV path planning by receding-horizon MILP: a testbed")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(UAVRHC_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(UAVRHC_TOP_LEVEL ON)
endif()

option(UAVRHC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(UAVRHC_BUILD_TESTS "Build the tests" ${UAVRHC_TOP_LEVEL})
option(UAVRHC_BUILD_BENCH "Build the benchmarks" ${UAVRHC_TOP_LEVEL})
option(UAVRHC_BUILD_APP "Build the uavrhc command-line program" ON)
# Sanitizer builds (`make sanitize`, `make fuzz`): "address,undefined" or "thread"; FUZZ adds
# the libFuzzer harnesses of tests/fuzz (clang).
set(UAVRHC_SANITIZE "" CACHE STRING "Build everything with -fsanitize=<this>")
option(UAVRHC_FUZZ "Build the libFuzzer harnesses (clang; with coverage instrumentation)" OFF)
if(UAVRHC_SANITIZE)
  # Line tables are all a sanitizer's report needs (file:line per frame); full debug info made
  # the ASan build about 20 % slower (clang-14, measured on app/main.cpp, collision_check.cpp).
  add_compile_options(-fsanitize=${UAVRHC_SANITIZE} -fno-omit-frame-pointer
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=${UAVRHC_SANITIZE})
  if(UAVRHC_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
if(UAVRHC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
set(UAVRHC_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Where the real city meshes live (tests and benchmarks skip them when absent)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(cmake/UavrhcHelpers.cmake)

# Dependencies (Debian 12 packages; scripts/install-deps.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(ccd REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(world)
add_subdirectory(planner)
add_subdirectory(render)
if(UAVRHC_BUILD_APP)
  find_package(CLI11 REQUIRED)
  add_subdirectory(app)
endif()
if(UAVRHC_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  add_subdirectory(tests)
endif()
if(UAVRHC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(UAVRHC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installed CMake package: find_package(uavrhc) gives uavrhc::world, uavrhc::planner,
# uavrhc::render.
include(CMakePackageConfigHelpers)
install(EXPORT uavrhcTargets NAMESPACE uavrhc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrhc)
configure_package_config_file(cmake/uavrhcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/uavrhcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrhc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/uavrhcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uavrhcConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/uavrhcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrhc)
