# A user's project: find the installed spot, link it, nothing else.
# SPOT_FLAVOUR empty (the default) is what a user writes; `static` or
# `shared` asks for that library by component.
cmake_minimum_required(VERSION 3.25)
project(spot_consumer LANGUAGES CXX)
set(SPOT_FLAVOUR "" CACHE STRING "spot component to ask for: empty, shared or static")
if(SPOT_FLAVOUR)
  find_package(spot 0.1 CONFIG REQUIRED COMPONENTS ${SPOT_FLAVOUR})
else()
  find_package(spot 0.1 CONFIG REQUIRED)
endif()
add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE spot::spot)
