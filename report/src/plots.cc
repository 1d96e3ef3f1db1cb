#include "plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "format.h"

namespace roboplace::report::internal {

std::pair<double, double> FiniteRange(const std::vector<double>& values) {
  const double inf = std::numeric_limits<double>::infinity();
  double lo = inf, hi = -inf;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

std::pair<double, double> PaddedRange(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(1e-6, 0.1 * std::abs(hi));
    return {lo - pad, hi + pad};
  }
  const double pad = 0.06 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double residual = raw / magnitude;
  const double step = magnitude * (residual < 1.5   ? 1.0
                                   : residual < 3.0 ? 2.0
                                   : residual < 7.0 ? 5.0
                                                    : 10.0);
  const double eps = step * 1e-9;
  for (long long i = static_cast<long long>(std::ceil((lo - eps) / step));
       i * step <= hi + eps && ticks.size() < 100; ++i) {
    ticks.push_back(static_cast<double>(i) * step);
  }
  return ticks;
}

std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0.0) || !std::isfinite(hi) || hi <= lo) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int k1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const bool fine = k1 - k0 <= 2;
  for (int k = k0; k <= k1 && ticks.size() < 60; ++k) {
    for (const double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  }
  return ticks;
}

std::string TickLabel(double value, double spacing) {
  if (!std::isfinite(value)) return Fixed(value, 0);
  const double a = std::abs(value);
  if (a != 0.0 && (a >= 1e5 || a < 1e-3)) {
    std::string text = fmt::format("{:.0e}", value);  // "1e+06"
    const size_t e = text.find("e+0");
    if (e != std::string::npos) text.erase(e + 1, 2);
    return text;
  }
  int decimals = 0;
  if (spacing > 0.0 && std::isfinite(spacing) && spacing < 1.0) {
    decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(spacing) - 1e-9)), 0, 6);
  }
  return Fixed(value, decimals);
}

PlotFrame::PlotFrame(svg::Builder* builder, double left, double top, double width, double height,
                     AxisSpec x, AxisSpec y, std::string clip_id)
    : b_(builder),
      left_(left),
      top_(top),
      width_(width),
      height_(height),
      x_(std::move(x)),
      y_(std::move(y)),
      clip_id_(std::move(clip_id)) {
  auto sanitize = [](AxisSpec& a) {
    if (!std::isfinite(a.min) || !std::isfinite(a.max)) {
      a.min = 0.0;
      a.max = 1.0;
    }
    if (a.log && !(a.min > 0.0)) a.log = false;
    if (a.max <= a.min) a.max = a.min + (a.log ? a.min : 1.0);
  };
  sanitize(x_);
  sanitize(y_);
  b_->Rect(left_, top_, width_, height_, svg::Style().Class("plotbg"));
  b_->ClipRect(clip_id_, left_, top_, width_, height_);
  const std::vector<double> xt =
      x_.log ? LogTicks(x_.min, x_.max) : NiceTicks(x_.min, x_.max, std::max(2, int(width_ / 70)));
  const std::vector<double> yt =
      y_.log ? LogTicks(y_.min, y_.max) : NiceTicks(y_.min, y_.max, std::max(2, int(height_ / 40)));
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : xt) {
    const double px = Map(t, y_.min).x;
    b_->Line({px, top_}, {px, top_ + height_}, svg::Style().Class("grid"));
    b_->Text({px, top_ + height_ + 13}, TickLabel(t, x_.log ? t : xs),
             svg::TextStyle().Size(10).Anchor("middle").Class("tick"));
  }
  for (const double t : yt) {
    const double py = Map(x_.min, t).y;
    b_->Line({left_, py}, {left_ + width_, py}, svg::Style().Class("grid"));
    b_->Text({left_ - 4, py + 3.5}, TickLabel(t, y_.log ? t : ys),
             svg::TextStyle().Size(10).Anchor("end").Class("tick"));
  }
  b_->Rect(left_, top_, width_, height_, svg::Style().Class("frame"));
  if (!x_.label.empty()) {
    b_->Text({left_ + width_ / 2, top_ + height_ + 28}, x_.label,
             svg::TextStyle().Size(11).Anchor("middle").Class("axl"));
  }
  if (!y_.label.empty()) {
    const svg::Point at{left_ - 36, top_ + height_ / 2};
    b_->Text(at, y_.label, svg::TextStyle().Size(11).Anchor("middle").Class("axl").Rotate(-90));
  }
}

double PlotFrame::Fraction(const AxisSpec& axis, double value) const {
  if (axis.log) {
    if (!(value > 0.0)) return std::nan("");
    return (std::log10(value) - std::log10(axis.min)) /
           (std::log10(axis.max) - std::log10(axis.min));
  }
  return (value - axis.min) / (axis.max - axis.min);
}

svg::Point PlotFrame::Map(double x, double y) const {
  return {left_ + width_ * Fraction(x_, x), top_ + height_ * (1.0 - Fraction(y_, y))};
}

std::array<std::uint8_t, 3> Viridis(double t) {
  // matplotlib's viridis at t = 0, 0.1, ..., 1.
  static constexpr std::uint8_t kAnchors[11][3] = {{68, 1, 84},    {72, 36, 117},  {65, 68, 135},
                                                   {53, 95, 141},  {42, 120, 142}, {33, 145, 140},
                                                   {34, 168, 132}, {68, 191, 112}, {122, 209, 81},
                                                   {189, 223, 38}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0) * 10.0;
  const int i = std::min(9, static_cast<int>(std::floor(t)));
  const double f = t - i;
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<std::uint8_t>(
        std::lround(kAnchors[i][c] + f * (kAnchors[i + 1][c] - kAnchors[i][c])));
  }
  return rgb;
}

std::string HexColour(const std::array<std::uint8_t, 3>& rgb) {
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

namespace {

std::uint32_t Crc32(const std::uint8_t* data, size_t size, std::uint32_t crc = 0) {
  static const auto kTable = [] {
    std::array<std::uint32_t, 256> table{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      table[n] = c;
    }
    return table;
  }();
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = kTable[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void PutU32(std::vector<std::uint8_t>* out, std::uint32_t v) {
  out->push_back(static_cast<std::uint8_t>(v >> 24));
  out->push_back(static_cast<std::uint8_t>(v >> 16));
  out->push_back(static_cast<std::uint8_t>(v >> 8));
  out->push_back(static_cast<std::uint8_t>(v));
}

void PutChunk(std::vector<std::uint8_t>* png, const char type[4],
              const std::vector<std::uint8_t>& data) {
  PutU32(png, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png->insert(png->end(), body.begin(), body.end());
  PutU32(png, Crc32(body.data(), body.size()));
}

std::string Base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t(bytes[i]) << 16) |
                            (i + 1 < bytes.size() ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t(bytes[i + 2]) : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

}  // namespace

std::string PaletteImageDataUri(int width, int height, const std::vector<std::uint8_t>& indices,
                                const std::vector<std::array<std::uint8_t, 3>>& palette) {
  if (width <= 0 || height <= 0 || palette.empty() || palette.size() > 256 ||
      indices.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    return "";
  }
  // Scanlines with filter type 0 (none), one palette index per pixel.
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<size_t>(height) * (static_cast<size_t>(width) + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    const auto row = indices.begin() + static_cast<std::ptrdiff_t>(y) * width;
    raw.insert(raw.end(), row, row + width);
  }
  // zlib stream of stored (uncompressed) deflate blocks.
  std::vector<std::uint8_t> z = {0x78, 0x01};
  size_t pos = 0;
  do {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xff));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xff));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + pos, raw.begin() + pos + n);
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t byte : raw) {
    a = (a + byte) % 65521;
    b = (b + a) % 65521;
  }
  PutU32(&z, (b << 16) | a);

  std::vector<std::uint8_t> plte;
  for (const auto& rgb : palette) plte.insert(plte.end(), rgb.begin(), rgb.end());
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  std::vector<std::uint8_t> ihdr;
  PutU32(&ihdr, static_cast<std::uint32_t>(width));
  PutU32(&ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, 3, 0, 0, 0});  // 8-bit palette, deflate, no filter, no interlace.
  PutChunk(&png, "IHDR", ihdr);
  PutChunk(&png, "PLTE", plte);
  PutChunk(&png, "tRNS", {0});  // Index 0 is transparent, the others opaque.
  PutChunk(&png, "IDAT", z);
  PutChunk(&png, "IEND", {});
  return "data:image/png;base64," + Base64(png);
}

}  // namespace roboplace::report::internal
