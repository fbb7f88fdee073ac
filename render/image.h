#pragma once
// RGBA images and PNG files (libpng).
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"

namespace qocsim::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // top row first
};

core::Status WritePng(const Image& image, const std::string& path, int compression = 1);
core::Result<Image> ReadPng(const std::string& path);

// Mean absolute difference per channel (0..255) and the fraction of pixels differing by more
// than `threshold` in any channel: for golden-image tests with a tolerance.
struct ImageDiff {
  double mean_abs = 0.0;
  double fraction_over = 0.0;
};
core::Result<ImageDiff> Compare(const Image& a, const Image& b, int threshold = 16);

}  // namespace qocsim::render
