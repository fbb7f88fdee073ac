#pragma once
// Text for frames: FreeType rasterises a TrueType font into one glyph atlas per pixel size
// (code points 32..255: ASCII and Latin-1, which holds the degree, plus-minus, micro and
// multiplication signs). The default font is DejaVu Sans from Debian's fonts-dejavu-core.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"

namespace qocsim::render {

inline constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Glyph {
  int x = 0, y = 0, w = 0, h = 0;  // in the atlas [px]
  int left = 0, top = 0;           // bitmap offset from the pen position (top: above baseline)
  float advance = 0;               // [px]
};

struct GlyphAtlas {
  int size_px = 0, width = 0, height = 0;
  std::vector<std::uint8_t> alpha;  // width x height coverage, top row first
  std::array<Glyph, 256> glyphs{};
};

class Font {
 public:
  // `path` empty: kDefaultFont. A missing or unreadable font is bad input of `flag`.
  static core::Result<std::unique_ptr<Font>> Load(const std::string& path,
                                                  const std::string& flag = "--font");
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const GlyphAtlas& Atlas(int size_px);  // rasterised on first use, 6..200 px
  float Width(const std::string& utf8, int size_px);
  const std::string& path() const { return path_; }

 private:
  Font() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::map<int, GlyphAtlas> atlases_;
};

// The code points of a UTF-8 string, 32..255; anything else becomes '?'.
std::vector<unsigned char> Latin1CodePoints(const std::string& utf8);

}  // namespace qocsim::render
