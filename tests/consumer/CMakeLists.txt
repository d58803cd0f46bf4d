# A downstream project: uses the installed uavrhc package the way a user would.
cmake_minimum_required(VERSION 3.22)
project(uavrhc_consumer LANGUAGES CXX)
find_package(uavrhc REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE uavrhc::world uavrhc::planner)
