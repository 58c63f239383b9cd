# hapfem-view: the viewer (GLFW + OpenGL 2.1; PNG screenshots with libpng) (docs/CLIENTS.md).
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PNG REQUIRED)
add_executable(hapfem-view bitmap_font.cc main.cc png_file.cc scene_view.cc)
target_link_libraries(hapfem-view PRIVATE hapfem_client glfw OpenGL::GL PNG::PNG CLI11::CLI11
                      hapfem_warnings)
