# A program that uses an installed granwave: find_package(granwave) -> granwave::granwave.
cmake_minimum_required(VERSION 3.20)
project(granwave_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(granwave REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE granwave::granwave)
