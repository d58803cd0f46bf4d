add_executable(uavrhc main.cpp report.cpp figures.cpp viewer_output.cpp)
target_link_libraries(uavrhc PRIVATE uavrhc::planner uavrhc::render uavrhc::world CLI11::CLI11
                                     fmt::fmt nlohmann_json::nlohmann_json)
target_include_directories(uavrhc PRIVATE ${PROJECT_SOURCE_DIR})
uavrhc_set_warnings(uavrhc)
install(TARGETS uavrhc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
