# One test executable per module, files mirroring the code they test.
include(GoogleTest)

add_subdirectory(solver)
add_subdirectory(io)
add_subdirectory(protocol)
add_subdirectory(server)
