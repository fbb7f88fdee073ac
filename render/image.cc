#include "render/image.h"

#include <fmt/format.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/cleanup.h"

namespace qocsim::render {

core::Status WritePng(const Image& image, const std::string& path, int compression) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return core::RuntimeFailure("cannot write", core::AtFile(path));
  core::RegisterTemporary(tmp);  // an interrupt removes it
  struct Release {
    const std::string& p;
    ~Release() { core::ReleaseTemporary(p); }
  } release{tmp};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    return core::RuntimeFailure("PNG encoding failed", core::AtFile(path));
  }
  png_init_io(png, f);
  png_set_compression_level(png, compression);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(
        png, const_cast<png_bytep>(&image.rgba[static_cast<std::size_t>(y) * image.width * 4]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) {
    std::remove(tmp.c_str());
    return core::RuntimeFailure("write failed", core::AtFile(path));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return core::RuntimeFailure("cannot rename into place", core::AtFile(path));
  return core::Ok{};
}

core::Result<Image> ReadPng(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    return core::BadInput("not a PNG file", core::AtFile(path));
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    return core::BadInput("corrupt PNG file", core::AtFile(path));
  }
  return out;
}

core::Result<ImageDiff> Compare(const Image& a, const Image& b, int threshold) {
  if (a.width != b.width || a.height != b.height) {
    return core::BadInput(
        fmt::format("sizes differ: {}x{} vs {}x{}", a.width, a.height, b.width, b.height));
  }
  ImageDiff d;
  std::size_t over = 0;
  double sum = 0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      const int diff = std::abs(static_cast<int>(a.rgba[p + c]) - static_cast<int>(b.rgba[p + c]));
      sum += diff;
      worst = std::max(worst, diff);
    }
    over += worst > threshold;
  }
  d.mean_abs = sum / static_cast<double>(a.rgba.size());
  d.fraction_over = static_cast<double>(over) / (a.rgba.size() / 4.0);
  return d;
}

}  // namespace qocsim::render
