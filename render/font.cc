#include "render/font.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

namespace qocsim::render {

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

core::Result<std::unique_ptr<Font>> Font::Load(const std::string& requested,
                                               const std::string& flag) {
  const std::string path = requested.empty() ? kDefaultFont : requested;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return core::BadInput(
        requested.empty()
            ? fmt::format("no font at {}: install fonts-dejavu-core (scripts/setup) or give "
                          "--font FILE",
                          path)
            : fmt::format("{} is not a font file", path),
        core::AtFlag(flag));
  }
  std::unique_ptr<Font> font(new Font());
  font->impl_ = std::make_unique<Impl>();
  font->path_ = path;
  if (FT_Init_FreeType(&font->impl_->library) != 0) {
    return core::RuntimeFailure("FreeType did not start", core::AtFlag(flag));
  }
  if (FT_New_Face(font->impl_->library, path.c_str(), 0, &font->impl_->face) != 0) {
    return core::BadInput(fmt::format("{}: FreeType cannot read this font", path),
                          core::AtFlag(flag));
  }
  return font;
}

Font::~Font() = default;

const GlyphAtlas& Font::Atlas(int size_px) {
  size_px = std::clamp(size_px, 6, 200);
  auto found = atlases_.find(size_px);
  if (found != atlases_.end()) return found->second;
  GlyphAtlas a;
  a.size_px = size_px;
  FT_Face face = impl_->face;
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size_px));
  // Shelf packing into a 16-glyph-wide atlas of cells sized for the largest glyph.
  const int cell = 2 * size_px + 2;
  a.width = 16 * cell;
  a.height = 14 * cell;  // code points 32..255 = 224 = 16 x 14
  a.alpha.assign(static_cast<std::size_t>(a.width) * a.height, 0);
  for (int cp = 32; cp < 256; ++cp) {
    if (FT_Load_Char(face, static_cast<FT_ULong>(cp), FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = face->glyph;
    Glyph& out = a.glyphs[cp];
    const int k = cp - 32;
    out.x = (k % 16) * cell + 1;
    out.y = (k / 16) * cell + 1;
    out.w = std::min(static_cast<int>(g->bitmap.width), cell - 2);
    out.h = std::min(static_cast<int>(g->bitmap.rows), cell - 2);
    out.left = g->bitmap_left;
    out.top = g->bitmap_top;
    out.advance = static_cast<float>(g->advance.x) / 64.0f;
    for (int row = 0; row < out.h; ++row) {
      for (int col = 0; col < out.w; ++col) {
        a.alpha[static_cast<std::size_t>(out.y + row) * a.width + out.x + col] =
            g->bitmap.buffer[row * g->bitmap.pitch + col];
      }
    }
  }
  return atlases_.emplace(size_px, std::move(a)).first->second;
}

float Font::Width(const std::string& utf8, int size_px) {
  const GlyphAtlas& a = Atlas(size_px);
  float w = 0;
  for (const unsigned char cp : Latin1CodePoints(utf8)) w += a.glyphs[cp].advance;
  return w;
}

std::vector<unsigned char> Latin1CodePoints(const std::string& s) {
  std::vector<unsigned char> out;
  for (std::size_t k = 0; k < s.size();) {
    const auto c = static_cast<unsigned char>(s[k]);
    unsigned cp = '?';
    std::size_t len = 1;
    if (c < 0x80) {
      cp = c;
    } else if ((c & 0xE0) == 0xC0 && k + 1 < s.size()) {
      cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[k + 1]) & 0x3Fu);
      len = 2;
    } else {
      len = (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 1;
    }
    out.push_back(cp >= 32 && cp < 256 ? static_cast<unsigned char>(cp) : '?');
    k += len;
  }
  return out;
}

}  // namespace qocsim::render
