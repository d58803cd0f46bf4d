# uavrhc_set_warnings(target): -Wall -Wextra, and -Werror when UAVRHC_WARNINGS_AS_ERRORS is on.
function(uavrhc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(UAVRHC_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# uavrhc_add_library(name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...]): a module library
# uavrhc_<name> with the alias uavrhc::<name>, headers under <module>/, installed and exported.
function(uavrhc_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;HEADERS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(uavrhc_${name} STATIC ${ARG_SOURCES} ${ARG_HEADERS})
  add_library(uavrhc::${name} ALIAS uavrhc_${name})
  set_target_properties(uavrhc_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME uavrhc_${name})
  target_compile_features(uavrhc_${name} PUBLIC cxx_std_17)
  target_include_directories(uavrhc_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/uavrhc>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(uavrhc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  uavrhc_set_warnings(uavrhc_${name})
  install(TARGETS uavrhc_${name} EXPORT uavrhcTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${ARG_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uavrhc/${name})
endfunction()

# uavrhc_add_test(name SOURCES ... LIBS ...): a Catch2 test executable, its cases registered
# with ctest one by one.
function(uavrhc_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE uavrhc_test_main ${ARG_LIBS})
  uavrhc_set_warnings(${name})
  target_compile_definitions(${name} PRIVATE
    UAVRHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UAVRHC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    UAVRHC_SHARED_DATA_DIR="${UAVRHC_SHARED_DATA_DIR}")
  # Exit 77: every case run skipped (tests/support/skip.h); ctest shows it as skipped.
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES TIMEOUT 900
                       SKIP_RETURN_CODE 77)
endfunction()
