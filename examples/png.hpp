#pragma once
// A tiny dependency-free PNG writer for the examples: 8-bit palette (indexed-colour) images, the
// zlib stream made of uncompressed ("stored") deflate blocks, CRC-32 per chunk and Adler-32 over the
// image data (PNG spec, RFC 1950 / 1951). One byte per pixel keeps the files a third of RGB's size.
#include <anydim/core/errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace anydim::png {

/// 5 x 7 pixel upper-case glyphs (digits, A-Z, a few symbols; lower case is drawn as upper case).
inline const std::array<std::uint8_t, 7>* glyph(char c) {
  struct G {
    char c;
    std::array<std::uint8_t, 7> rows;
  };
  static const G font[] = {
      {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
      {'+', {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00}}, {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
      {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}}, {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
      {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}}, {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
      {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}}, {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
      {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}}, {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
      {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}}, {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
      {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}}, {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
      {':', {0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00}}, {'=', {0x00, 0x00, 0x1f, 0x00, 0x1f, 0x00, 0x00}},
      {'A', {0x0e, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11}}, {'B', {0x1e, 0x11, 0x11, 0x1e, 0x11, 0x11, 0x1e}},
      {'C', {0x0e, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0e}}, {'D', {0x1c, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1c}},
      {'E', {0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f}}, {'F', {0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x10}},
      {'G', {0x0e, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0f}}, {'H', {0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11}},
      {'I', {0x0e, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c}},
      {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f}},
      {'M', {0x11, 0x1b, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
      {'O', {0x0e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e}}, {'P', {0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10, 0x10}},
      {'Q', {0x0e, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0d}}, {'R', {0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11}},
      {'S', {0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e}}, {'T', {0x1f, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
      {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04}},
      {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a}}, {'X', {0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11}},
      {'Y', {0x11, 0x11, 0x11, 0x0a, 0x04, 0x04, 0x04}}, {'Z', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f}},
  };
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const G& g : font)
    if (g.c == c) return &g.rows;
  return nullptr; // space and unknown characters: blank
}

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// An indexed-colour image: pixel values index a palette of up to 256 colours.
class IndexedImage {
public:
  IndexedImage(int width, int height, std::vector<Rgb> palette, std::uint8_t background = 0)
      : w_(width), h_(height), palette_(std::move(palette)),
        px_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), background) {
    if (width <= 0 || height <= 0) raise<input_error>("png: image size ", width, " x ", height);
    if (palette_.empty() || palette_.size() > 256)
      raise<input_error>("png: palette needs 1..256 colours, got ", palette_.size());
  }
  [[nodiscard]] int width() const { return w_; }
  [[nodiscard]] int height() const { return h_; }
  [[nodiscard]] const std::vector<Rgb>& palette() const { return palette_; }
  [[nodiscard]] const std::vector<std::uint8_t>& pixels() const { return px_; }
  /// Sets pixel (x, y), y down; ignores pixels outside the image.
  void set(int x, int y, std::uint8_t c) {
    if (x >= 0 && y >= 0 && x < w_ && y < h_) px_[static_cast<std::size_t>(y) * w_ + x] = c;
  }
  [[nodiscard]] std::uint8_t get(int x, int y) const { return px_[static_cast<std::size_t>(y) * w_ + x]; }
  /// A filled square of side `size` pixels centred at (x, y).
  void dot(double x, double y, int size, std::uint8_t c) {
    const int x0 = static_cast<int>(std::floor(x - 0.5 * size + 0.5)),
              y0 = static_cast<int>(std::floor(y - 0.5 * size + 0.5));
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i)
        set(x0 + i, y0 + j, c);
  }
  /// Text in the 5 x 7 font at pixel scale `scale`, top-left corner (x, y); returns the end x.
  int text(int x, int y, const std::string& s, std::uint8_t c, int scale = 2) {
    for (const char ch : s) {
      if (const auto* g = glyph(ch))
        for (int r = 0; r < 7; ++r)
          for (int k = 0; k < 5; ++k)
            if (((*g)[r] >> (4 - k)) & 1u)
              rect(x + k * scale, y + r * scale, x + (k + 1) * scale - 1, y + (r + 1) * scale - 1, c);
      x += 6 * scale;
    }
    return x;
  }
  void rect(int x0, int y0, int x1, int y1, std::uint8_t c) { // filled, inclusive
    for (int y = std::max(0, y0); y <= std::min(h_ - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(w_ - 1, x1); ++x)
        px_[static_cast<std::size_t>(y) * w_ + x] = c;
  }

private:
  int w_, h_;
  std::vector<Rgb> palette_;
  std::vector<std::uint8_t> px_;
};

namespace detail {
inline std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t c = 0xffffffffu) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t v = i;
      for (int k = 0; k < 8; ++k)
        v = (v & 1u) ? 0xedb88320u ^ (v >> 1) : v >> 1;
      t[i] = v;
    }
    return t;
  }();
  for (std::size_t i = 0; i < n; ++i)
    c = table[(c ^ p[i]) & 0xffu] ^ (c >> 8);
  return c;
}
inline void put32(std::vector<std::uint8_t>& o, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8)
    o.push_back(static_cast<std::uint8_t>(v >> s));
}
inline void chunk(std::ofstream& f, const char* type, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> buf;
  put32(buf, static_cast<std::uint32_t>(data.size()));
  buf.insert(buf.end(), type, type + 4);
  buf.insert(buf.end(), data.begin(), data.end());
  const std::uint32_t crc = crc32(buf.data() + 4, buf.size() - 4) ^ 0xffffffffu;
  put32(buf, crc);
  f.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
}
/// zlib stream of stored deflate blocks (no compression) with the Adler-32 trailer.
inline std::vector<std::uint8_t> zlib_stored(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> z{0x78, 0x01};
  std::size_t pos = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - pos);
    z.push_back(pos + len == raw.size() ? 1 : 0); // BFINAL, BTYPE = 00
    z.push_back(static_cast<std::uint8_t>(len & 0xff));
    z.push_back(static_cast<std::uint8_t>(len >> 8));
    z.push_back(static_cast<std::uint8_t>(~len & 0xff));
    z.push_back(static_cast<std::uint8_t>((~len >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + len));
    pos += len;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t v : raw) {
    a = (a + v) % 65521u;
    b = (b + a) % 65521u;
  }
  put32(z, (b << 16) | a);
  return z;
}
} // namespace detail

/// Writes the image as an 8-bit indexed-colour PNG. Throws io_error when the file cannot be written.
inline void write(const std::filesystem::path& path, const IndexedImage& img) {
  std::ofstream f(path, std::ios::binary);
  if (!f) raise<io_error>("png: cannot open ", path.string(), " for writing");
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  f.write(reinterpret_cast<const char*>(sig), 8);
  std::vector<std::uint8_t> ihdr;
  detail::put32(ihdr, static_cast<std::uint32_t>(img.width()));
  detail::put32(ihdr, static_cast<std::uint32_t>(img.height()));
  ihdr.insert(ihdr.end(),
              {8, 3, 0, 0, 0}); // bit depth 8, colour type 3 (palette), deflate, filter 0, no interlace
  detail::chunk(f, "IHDR", ihdr);
  std::vector<std::uint8_t> plte;
  for (const Rgb& c : img.palette())
    plte.insert(plte.end(), {c.r, c.g, c.b});
  detail::chunk(f, "PLTE", plte);
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(img.width() + 1) * static_cast<std::size_t>(img.height()));
  for (int y = 0; y < img.height(); ++y) {
    raw.push_back(0); // filter: none
    const auto* row = img.pixels().data() + static_cast<std::size_t>(y) * img.width();
    raw.insert(raw.end(), row, row + img.width());
  }
  detail::chunk(f, "IDAT", detail::zlib_stored(raw));
  detail::chunk(f, "IEND", {});
  if (!f) raise<io_error>("png: write to ", path.string(), " failed");
}

} // namespace anydim::png
