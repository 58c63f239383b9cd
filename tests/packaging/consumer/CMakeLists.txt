# An outside project, as a user writes it against an installed hapfem (docs/CLIENTS.md):
# a C++ program on hapfem::client and the C example on hapfem::c_api. Built by consumers.sh.
cmake_minimum_required(VERSION 3.25)
project(hapfem_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(hapfem 0.1 REQUIRED)

add_executable(press_cxx press.cc)
target_link_libraries(press_cxx PRIVATE hapfem::client)

add_executable(press_c ${HAPFEM_C_EXAMPLE})
target_link_libraries(press_c PRIVATE hapfem::c_api m)
