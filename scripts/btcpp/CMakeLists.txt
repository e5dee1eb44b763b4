# bwi-btcpp against BehaviorTree.CPP's own source (BTCPP_SOURCE: the BehaviorTree.CPP folder of the
# behaviortreepy sdist), as a static library without Groot2, SQLite, tools, examples or tests.
cmake_minimum_required(VERSION 3.16.3)
project(bwi_btcpp CXX)
set(CMAKE_CXX_STANDARD 17)
set(BTCPP_SHARED_LIBS OFF CACHE BOOL "" FORCE)
set(BTCPP_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(BTCPP_EXAMPLES OFF CACHE BOOL "" FORCE)
set(BUILD_TESTING OFF CACHE BOOL "" FORCE)
set(BTCPP_GROOT_INTERFACE OFF CACHE BOOL "" FORCE)
set(BTCPP_SQLITE_LOGGING OFF CACHE BOOL "" FORCE)
add_subdirectory(${BTCPP_SOURCE} btcpp EXCLUDE_FROM_ALL)
add_executable(bwi-btcpp bwi_btcpp.cpp)
# BT.CPP's own BTCPP_LIBRARY_VERSION is the top project's version (ours has none): take it from its package.xml
file(READ ${BTCPP_SOURCE}/package.xml BTCPP_PACKAGE)
string(REGEX MATCH "<version>([0-9.]+)</version>" _ "${BTCPP_PACKAGE}")
target_compile_definitions(bwi-btcpp PRIVATE BWI_BTCPP_VERSION="${CMAKE_MATCH_1}")
target_include_directories(bwi-btcpp PRIVATE ${BTCPP_SOURCE}/3rdparty)
target_link_libraries(bwi-btcpp PRIVATE behaviortree_cpp)
