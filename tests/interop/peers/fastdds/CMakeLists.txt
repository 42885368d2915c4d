# fdds_peer: Fast DDS 2.9 (Debian libfastrtps-dev) peer for metro_ride's interop tests.
# Build with tests/interop/peers/fastdds/build.sh. The IDL is generated from msg/**/*.msg at build time
# (msg2idl.py, rosbags' parser), then fastddsgen generates the C++ types; nothing generated is
# kept in the source tree.
cmake_minimum_required(VERSION 3.16)
project(fdds_peer CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

# A Python that can import rosbags (the repo's .venv by default; build.sh passes it).
set(MSG2IDL_PYTHON "python3" CACHE FILEPATH "Python interpreter with rosbags for msg2idl.py")
find_program(FASTDDSGEN fastddsgen REQUIRED)

get_filename_component(REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../../.." ABSOLUTE)
file(GLOB_RECURSE MSG_FILES CONFIGURE_DEPENDS "${REPO_ROOT}/msg/*.msg")

set(GEN "${CMAKE_CURRENT_BINARY_DIR}/gen")
# The list of .msg files as a file of its own, rewritten only when the list changes: a removed
# .msg makes no remaining input newer than the IDL, but it changes this file.
string(REPLACE ";" "\n" MSG_LIST "${MSG_FILES}")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/msg_files.txt" CONTENT "${MSG_LIST}\n")
set(GEN_SOURCES "${GEN}/ride_types.cxx" "${GEN}/ride_typesPubSubTypes.cxx")
set(GEN_HEADERS "${GEN}/ride_types.h" "${GEN}/ride_typesPubSubTypes.h" "${GEN}/ride_types_json.hpp")

add_custom_command(
  OUTPUT "${GEN}/ride_types.idl" "${GEN}/ride_types_json.hpp"
  COMMAND "${MSG2IDL_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/msg2idl.py" "${GEN}"
  DEPENDS ${MSG_FILES} "${CMAKE_CURRENT_BINARY_DIR}/msg_files.txt"
          "${CMAKE_CURRENT_SOURCE_DIR}/msg2idl.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/../msg_defs.py"
  COMMENT "msg2idl: msg/**/*.msg -> ride_types.idl"
  VERBATIM)

add_custom_command(
  OUTPUT ${GEN_SOURCES} "${GEN}/ride_types.h" "${GEN}/ride_typesPubSubTypes.h"
  COMMAND "${FASTDDSGEN}" -replace -d "${GEN}" "${GEN}/ride_types.idl"
  DEPENDS "${GEN}/ride_types.idl"
  WORKING_DIRECTORY "${GEN}"
  COMMENT "fastddsgen: ride_types.idl -> C++"
  VERBATIM)

add_executable(fdds_peer src/peer.cpp ${GEN_SOURCES} ${GEN_HEADERS})
target_include_directories(fdds_peer PRIVATE "${GEN}" "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(fdds_peer fastrtps fastcdr)
