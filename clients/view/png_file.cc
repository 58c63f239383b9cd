#include "clients/view/png_file.h"

#include <png.h>

#include <cstdio>
#include <memory>

namespace hapfem::client {
namespace {

// libpng reports errors by longjmp into this frame: nothing in it has a destructor.
bool WriteRows(FILE* file, int width, int height, const uint8_t* rgb) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<size_t>(3) * width * y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

bool WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
              std::string* error) {
  if (rgb.size() != static_cast<size_t>(3) * width * height) {
    *error = path + ": pixel count does not match the size";
    return false;
  }
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) {
    *error = path + ": cannot be written";
    return false;
  }
  if (!WriteRows(file.get(), width, height, rgb.data())) {
    *error = path + ": libpng failed to write it";
    return false;
  }
  return true;
}

}  // namespace hapfem::client
