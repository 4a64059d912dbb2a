# An out-of-tree consumer of the installed dosekit package, as flight software would write it.
# Built and run by run_consumer.cmake (test flight_install_consumer).
cmake_minimum_required(VERSION 3.25)
project(dosekit_consumer LANGUAGES CXX)
find_package(dosekit 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dosekit::flight)
