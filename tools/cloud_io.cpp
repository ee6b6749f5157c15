// Point cloud files (tools/cloud_io.hpp): the whole file read into memory, its header parsed,
// its data decoded field by field with every size checked before it is read.
#include "tools/cloud_io.hpp"

#include <lzf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "tools/outputs.hpp"

namespace twinbench {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw CloudFileError(path + ": " + what);
}

std::string ReadAll(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) Fail(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  std::string data;
  in.seekg(0, std::ios::end);
  data.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (!in) Fail(path, "cannot read");
  return data;
}

// The next line of `text` from `pos` (without its end), moving `pos` past it.
std::string_view NextLine(std::string_view text, std::size_t& pos) {
  const std::size_t end = std::min(text.find('\n', pos), text.size());
  std::string_view line = text.substr(pos, end - pos);
  pos = end < text.size() ? end + 1 : end;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

std::vector<std::string_view> Tokens(std::string_view line, bool commas = false) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  auto space = [&](char c) { return c == ' ' || c == '\t' || (commas && c == ','); };
  while (i < line.size()) {
    while (i < line.size() && space(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !space(line[j])) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::optional<double> ParseNumber(std::string_view s) {
  double v = 0.0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc() && p == end) return v;
  // from_chars does not read "nan" / "inf" signs the way every writer writes them.
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  if (lower == "nan" || lower == "-nan" || lower == "+nan") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (lower == "inf" || lower == "+inf" || lower == "infinity") {
    return std::numeric_limits<double>::infinity();
  }
  if (lower == "-inf" || lower == "-infinity") return -std::numeric_limits<double>::infinity();
  return std::nullopt;
}

std::optional<long long> ParseInteger(std::string_view s) {
  long long v = 0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc() && p == end) return v;
  return std::nullopt;
}

// A scalar's type: a PCD field's (TYPE F / U / I and SIZE) or a PLY property's.
struct Scalar {
  char kind = 'F';  ///< F(loat), U(nsigned), I(nteger)
  int size = 4;     ///< bytes
};

// The scalar at `p` as a double (little-endian unless `swap`); a float's bits as an
// unsigned integer with `bits` (rgb packed into a float, PCL's way).
double Decode(const unsigned char* p, Scalar s, bool swap = false) {
  unsigned char b[8];
  std::memcpy(b, p, s.size);
  if (swap) std::reverse(b, b + s.size);
  switch (s.kind) {
    case 'F':
      if (s.size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    case 'U': {
      std::uint64_t u = 0;
      std::memcpy(&u, b, s.size);
      return static_cast<double>(u);
    }
    default:
      switch (s.size) {
        case 1: {
          std::int8_t i;
          std::memcpy(&i, b, 1);
          return i;
        }
        case 2: {
          std::int16_t i;
          std::memcpy(&i, b, 2);
          return i;
        }
        case 4: {
          std::int32_t i;
          std::memcpy(&i, b, 4);
          return i;
        }
        default: {
          std::int64_t i;
          std::memcpy(&i, b, 8);
          return static_cast<double>(i);
        }
      }
  }
}

// The 0x00RRGGBB of a packed rgb / rgba scalar: its 4 bytes, a float's or an integer's.
std::uint32_t PackedBits(const unsigned char* p) {
  std::uint32_t u = 0;
  std::memcpy(&u, p, 4);
  return u;
}

std::uint32_t PackRgb(const Rgb& c) {
  return (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
}

Rgb UnpackRgb(std::uint32_t v) {
  return Rgb(static_cast<std::uint8_t>((v >> 16) & 0xff),
             static_cast<std::uint8_t>((v >> 8) & 0xff), static_cast<std::uint8_t>(v & 0xff));
}

// The points as read, before invalid ones are dropped: coordinates, and optionally colours
// and normals.
struct RawCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Rgb> colors;
  std::vector<Eigen::Vector3f> normals;
};

// Drops the points whose every coordinate is NaN; any other non-finite coordinate is an
// error naming the point. Normals are kept only when every kept point's is finite.
PointCloud Finish(const std::string& path, RawCloud raw, CloudFileInfo& info) {
  PointCloud cloud;
  const bool colors = !raw.colors.empty(), normals = !raw.normals.empty();
  cloud.points.reserve(raw.points.size());
  bool normals_ok = true;
  for (std::size_t i = 0; i < raw.points.size(); ++i) {
    const Eigen::Vector3f& p = raw.points[i];
    if (!p.allFinite()) {
      if (std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z())) {
        ++info.invalid_points;
        continue;
      }
      Fail(path, "point " + std::to_string(i) + ": coordinates (" + std::to_string(p.x()) + ", " +
                     std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                     ") not finite (only a point with every coordinate NaN is taken as an "
                     "invalid one and left out)");
    }
    cloud.points.push_back(p);
    if (colors) cloud.colors.push_back(raw.colors[i]);
    if (normals) {
      normals_ok = normals_ok && raw.normals[i].allFinite();
      cloud.normals.push_back(raw.normals[i]);
    }
  }
  if (normals && !normals_ok) {
    cloud.normals.clear();
    info.normals_dropped = true;
  }
  if (cloud.points.empty()) {
    Fail(path, raw.points.empty()
                   ? "no points"
                   : "no valid point (all " + std::to_string(raw.points.size()) + " are NaN)");
  }
  return cloud;
}

// ---------------------------------------------------------------------------------------
// PCD

struct PcdField {
  std::string name;
  Scalar scalar;
  int count = 1;
  std::size_t offset = 0;  ///< bytes into a point (binary) / first token (ascii)
  int token = 0;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 1, points = 0, point_bytes = 0;
  int tokens = 0;  ///< scalars per point
  std::string data;
  std::size_t data_start = 0;
};

PcdHeader ReadPcdHeader(const std::string& path, std::string_view text) {
  PcdHeader h;
  std::vector<std::string> names;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::optional<std::size_t> points;
  bool width_seen = false;
  std::size_t pos = 0;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    Fail(path, "header line " + std::to_string(line_no) + ": " + what);
  };
  while (pos < text.size()) {
    const std::string_view line = NextLine(text, pos);
    ++line_no;
    const std::vector<std::string_view> t = Tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key(t[0]);
    auto integer = [&](std::string_view s) {
      const std::optional<long long> v = ParseInteger(s);
      if (!v || *v < 0)
        fail(key + ": expected a non-negative integer, got '" + std::string(s) + "'");
      return static_cast<std::size_t>(*v);
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t k = 1; k < t.size(); ++k) names.emplace_back(t[k]);
    } else if (key == "SIZE") {
      for (std::size_t k = 1; k < t.size(); ++k) {
        const std::size_t s = integer(t[k]);
        if (s != 1 && s != 2 && s != 4 && s != 8)
          fail("SIZE " + std::to_string(s) + ": expected 1, 2, 4 or 8");
        sizes.push_back(static_cast<int>(s));
      }
    } else if (key == "TYPE") {
      for (std::size_t k = 1; k < t.size(); ++k) {
        if (t[k].size() != 1 || std::string("FUI").find(t[k][0]) == std::string::npos) {
          fail("TYPE '" + std::string(t[k]) + "': expected F, U or I");
        }
        types.push_back(t[k][0]);
      }
    } else if (key == "COUNT") {
      for (std::size_t k = 1; k < t.size(); ++k) {
        const std::size_t c = integer(t[k]);
        if (c < 1 || c > 100000) fail("COUNT " + std::to_string(c) + ": expected 1 to 100000");
        counts.push_back(static_cast<int>(c));
      }
    } else if (key == "WIDTH") {
      if (t.size() != 2) fail("WIDTH: expected one number");
      h.width = integer(t[1]);
      width_seen = true;
    } else if (key == "HEIGHT") {
      if (t.size() != 2) fail("HEIGHT: expected one number");
      h.height = integer(t[1]);
    } else if (key == "POINTS") {
      if (t.size() != 2) fail("POINTS: expected one number");
      points = integer(t[1]);
    } else if (key == "DATA") {
      if (t.size() != 2) fail("DATA: expected ascii, binary or binary_compressed");
      h.data = std::string(t[1]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed") {
        fail("DATA " + h.data + ": expected ascii, binary or binary_compressed");
      }
      h.data_start = pos;
      break;
    } else {
      fail("unknown key '" + key + "' (not a PCD file?)");
    }
  }
  if (h.data.empty()) Fail(path, "no DATA line: not a PCD file, or its header is cut off");
  if (names.empty()) Fail(path, "no FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() ||
      counts.size() != names.size()) {
    Fail(path, std::to_string(names.size()) + " FIELDS but " + std::to_string(sizes.size()) +
                   " SIZE, " + std::to_string(types.size()) + " TYPE and " +
                   std::to_string(counts.size()) + " COUNT entries");
  }
  if (!width_seen) Fail(path, "no WIDTH");
  if (h.width > 0 && h.height > std::numeric_limits<std::size_t>::max() / h.width) {
    Fail(path, "WIDTH x HEIGHT overflows");
  }
  h.points = points.value_or(h.width * h.height);
  if (h.points != h.width * h.height) {
    Fail(path, "POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT = " +
                   std::to_string(h.width) + " x " + std::to_string(h.height));
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    PcdField f{names[k], {types[k], sizes[k]}, counts[k], h.point_bytes, h.tokens};
    if (f.scalar.kind == 'F' && f.scalar.size != 4 && f.scalar.size != 8) {
      Fail(path, "field " + f.name + ": TYPE F of SIZE " + std::to_string(f.scalar.size));
    }
    h.point_bytes += static_cast<std::size_t>(f.scalar.size) * f.count;
    h.tokens += f.count;
    h.fields.push_back(f);
  }
  return h;
}

// The fields the bench reads, by index into the header's (-1: not there).
struct PcdLayout {
  int x = -1, y = -1, z = -1, rgb = -1, nx = -1, ny = -1, nz = -1;
};

PcdLayout LayoutOf(const std::string& path, const PcdHeader& h) {
  PcdLayout l;
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    const std::string& n = h.fields[k].name;
    int* slot = n == "x"          ? &l.x
                : n == "y"        ? &l.y
                : n == "z"        ? &l.z
                : n == "rgb"      ? &l.rgb
                : n == "rgba"     ? &l.rgb
                : n == "normal_x" ? &l.nx
                : n == "normal_y" ? &l.ny
                : n == "normal_z" ? &l.nz
                                  : nullptr;
    if (!slot) continue;
    if (h.fields[k].count != 1)
      Fail(path, "field " + n + ": COUNT " + std::to_string(h.fields[k].count) + ", expected 1");
    if (*slot >= 0) Fail(path, "field " + n + " twice");
    *slot = static_cast<int>(k);
  }
  if (l.x < 0 || l.y < 0 || l.z < 0) Fail(path, "no x, y and z fields");
  if (l.rgb >= 0 && h.fields[l.rgb].scalar.size != 4) Fail(path, "field rgb: SIZE is not 4");
  if ((l.nx >= 0) != (l.ny >= 0) || (l.ny >= 0) != (l.nz >= 0)) l.nx = l.ny = l.nz = -1;
  return l;
}

// Points from binary data: `field_start(k)` is where field k of point 0 lies and
// `stride(k)` the step between points (row-major: the point size; column-major: the field's
// size, binary_compressed's layout).
template <class Start, class Stride>
RawCloud DecodeBinary(const PcdHeader& h, const PcdLayout& l, const unsigned char* data,
                      Start field_start, Stride stride) {
  RawCloud raw;
  raw.points.resize(h.points);
  auto column = [&](int k, auto&& store) {
    const unsigned char* p = data + field_start(k);
    const std::size_t step = stride(k);
    const Scalar s = h.fields[k].scalar;
    for (std::size_t i = 0; i < h.points; ++i, p += step) store(i, p, s);
  };
  const int xyz[3] = {l.x, l.y, l.z};
  for (int a = 0; a < 3; ++a) {
    if (h.fields[xyz[a]].scalar.kind == 'F' && h.fields[xyz[a]].scalar.size == 4) {
      column(xyz[a], [&](std::size_t i, const unsigned char* p, Scalar) {
        std::memcpy(&raw.points[i][a], p, 4);
      });
    } else {
      column(xyz[a], [&](std::size_t i, const unsigned char* p, Scalar s) {
        raw.points[i][a] = static_cast<float>(Decode(p, s));
      });
    }
  }
  if (l.rgb >= 0) {
    raw.colors.resize(h.points);
    column(l.rgb, [&](std::size_t i, const unsigned char* p, Scalar) {
      raw.colors[i] = UnpackRgb(PackedBits(p));
    });
  }
  if (l.nx >= 0) {
    raw.normals.resize(h.points);
    const int n[3] = {l.nx, l.ny, l.nz};
    for (int a = 0; a < 3; ++a) {
      column(n[a], [&](std::size_t i, const unsigned char* p, Scalar s) {
        raw.normals[i][a] = static_cast<float>(Decode(p, s));
      });
    }
  }
  return raw;
}

RawCloud DecodeAscii(const std::string& path, const PcdHeader& h, const PcdLayout& l,
                     std::string_view text) {
  RawCloud raw;
  raw.points.reserve(h.points);
  if (l.rgb >= 0) raw.colors.reserve(h.points);
  if (l.nx >= 0) raw.normals.reserve(h.points);
  std::size_t pos = h.data_start;
  while (raw.points.size() < h.points) {
    if (pos >= text.size()) {
      Fail(path, "DATA ascii: " + std::to_string(raw.points.size()) +
                     " points, but the header says " + std::to_string(h.points));
    }
    const std::string_view line = NextLine(text, pos);
    const std::vector<std::string_view> t = Tokens(line);
    if (t.empty()) continue;
    const std::size_t i = raw.points.size();
    if (static_cast<int>(t.size()) != h.tokens) {
      Fail(path, "point " + std::to_string(i) + ": " + std::to_string(t.size()) +
                     " values, the fields have " + std::to_string(h.tokens));
    }
    auto number = [&](int k) {
      const std::optional<double> v = ParseNumber(t[h.fields[k].token]);
      if (!v) {
        Fail(path, "point " + std::to_string(i) + ": field " + h.fields[k].name + ": '" +
                       std::string(t[h.fields[k].token]) + "' is not a number");
      }
      return *v;
    };
    raw.points.emplace_back(number(l.x), number(l.y), number(l.z));
    if (l.rgb >= 0) {
      const std::string_view s = t[h.fields[l.rgb].token];
      std::uint32_t bits = 0;
      // PCL writes a float rgb in ASCII as its bits' unsigned integer (many opaque colours'
      // bits are NaNs); a number with a point or exponent is the float itself.
      if (h.fields[l.rgb].scalar.kind == 'F' && !ParseInteger(s)) {
        const float f = static_cast<float>(number(l.rgb));
        std::memcpy(&bits, &f, 4);
      } else {
        const std::optional<long long> u = ParseInteger(s);
        if (!u || *u < 0 || *u > 0xffffffffLL) {
          Fail(path, "point " + std::to_string(i) + ": rgb '" + std::string(s) +
                         "' is not a 32-bit unsigned integer");
        }
        bits = static_cast<std::uint32_t>(*u);
      }
      raw.colors.push_back(UnpackRgb(bits));
    }
    if (l.nx >= 0) raw.normals.emplace_back(number(l.nx), number(l.ny), number(l.nz));
  }
  return raw;
}

// liblzf's decompressed size is checked against the header's.
std::string Decompress(const std::string& path, std::string_view text, const PcdHeader& h) {
  const std::size_t at = h.data_start;
  if (text.size() < at + 8) Fail(path, "DATA binary_compressed: the sizes are cut off");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, text.data() + at, 4);
  std::memcpy(&uncompressed, text.data() + at + 4, 4);
  const std::size_t expected = h.points * h.point_bytes;
  if (uncompressed != expected) {
    Fail(path, "DATA binary_compressed: " + std::to_string(uncompressed) +
                   " bytes uncompressed, but the header's points take " + std::to_string(expected));
  }
  if (text.size() - at - 8 < compressed) {
    Fail(path, "DATA binary_compressed: truncated: " + std::to_string(text.size() - at - 8) +
                   " of " + std::to_string(compressed) + " compressed bytes");
  }
  std::string out(expected, '\0');
  if (expected == 0) return out;
  const unsigned int n = lzf_decompress(text.data() + at + 8, compressed, out.data(),
                                        static_cast<unsigned int>(expected));
  if (n != expected) {
    Fail(path, "DATA binary_compressed: the LZF data does not decompress to " +
                   std::to_string(expected) + " bytes (corrupt)");
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// PLY

struct PlyProperty {
  std::string name;
  Scalar scalar;
  bool list = false;
  Scalar count;  ///< a list's length type
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

std::optional<Scalar> PlyScalar(std::string_view t) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"char", {'I', 1}},  {"int8", {'I', 1}},    {"uchar", {'U', 1}},  {"uint8", {'U', 1}},
      {"short", {'I', 2}}, {"int16", {'I', 2}},   {"ushort", {'U', 2}}, {"uint16", {'U', 2}},
      {"int", {'I', 4}},   {"int32", {'I', 4}},   {"uint", {'U', 4}},   {"uint32", {'U', 4}},
      {"float", {'F', 4}}, {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}}};
  for (const auto& [name, s] : kTypes) {
    if (t == name) return s;
  }
  return std::nullopt;
}

}  // namespace

PointCloud ReadPcd(const std::string& path, CloudFileInfo* info_out) {
  const std::string text = ReadAll(path);
  CloudFileInfo info;
  info.bytes = text.size();
  const PcdHeader h = ReadPcdHeader(path, text);
  const PcdLayout l = LayoutOf(path, h);
  info.format = "pcd " + h.data;
  for (const PcdField& f : h.fields) info.fields.push_back(f.name);
  info.width = h.width;
  info.height = h.height;
  RawCloud raw;
  if (h.data == "ascii") {
    raw = DecodeAscii(path, h, l, text);
  } else if (h.data == "binary") {
    const std::size_t have = text.size() - h.data_start, need = h.points * h.point_bytes;
    if (have < need) {
      Fail(path, "DATA binary: truncated: " + std::to_string(have) + " bytes of data, " +
                     std::to_string(h.points) + " points of " + std::to_string(h.point_bytes) +
                     " bytes need " + std::to_string(need));
    }
    const auto* data = reinterpret_cast<const unsigned char*>(text.data() + h.data_start);
    raw = DecodeBinary(
        h, l, data, [&](int k) { return h.fields[k].offset; }, [&](int) { return h.point_bytes; });
  } else {
    const std::string data = Decompress(path, text, h);
    // Column-major: all of field 0, then all of field 1, ...
    std::vector<std::size_t> start(h.fields.size());
    for (std::size_t k = 1; k < h.fields.size(); ++k) {
      start[k] = start[k - 1] + h.points * h.fields[k - 1].scalar.size * h.fields[k - 1].count;
    }
    raw = DecodeBinary(
        h, l, reinterpret_cast<const unsigned char*>(data.data()), [&](int k) { return start[k]; },
        [&](int k) {
          return static_cast<std::size_t>(h.fields[k].scalar.size * h.fields[k].count);
        });
  }
  PointCloud cloud = Finish(path, std::move(raw), info);
  if (info_out) *info_out = info;
  return cloud;
}

PointCloud ReadPly(const std::string& path, CloudFileInfo* info_out) {
  const std::string text = ReadAll(path);
  CloudFileInfo info;
  info.bytes = text.size();
  std::size_t pos = 0;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    Fail(path, "header line " + std::to_string(line_no) + ": " + what);
  };
  if (NextLine(text, pos) != "ply") Fail(path, "does not start with 'ply': not a PLY file");
  ++line_no;
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (pos < text.size()) {
    const std::vector<std::string_view> t = Tokens(NextLine(text, pos));
    ++line_no;
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "format") {
      if (t.size() != 3) fail("format: expected '<kind> 1.0'");
      format = std::string(t[1]);
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        fail("format " + format + ": expected ascii, binary_little_endian or binary_big_endian");
      }
    } else if (t[0] == "element") {
      const std::optional<long long> n = t.size() == 3 ? ParseInteger(t[2]) : std::nullopt;
      if (!n || *n < 0) fail("element: expected a name and a count");
      elements.push_back({std::string(t[1]), static_cast<std::size_t>(*n), {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail("a property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        const std::optional<Scalar> c = PlyScalar(t[2]), s = PlyScalar(t[3]);
        if (!c || !s || c->kind == 'F') fail("property list: unknown types");
        p = {std::string(t[4]), *s, true, *c};
      } else if (t.size() == 3) {
        const std::optional<Scalar> s = PlyScalar(t[1]);
        if (!s) fail("property type '" + std::string(t[1]) + "' unknown");
        p.name = std::string(t[2]);
        p.scalar = *s;
      } else {
        fail("property: expected '<type> <name>' or 'list <count type> <type> <name>'");
      }
      elements.back().properties.push_back(p);
    } else {
      fail("unknown keyword '" + std::string(t[0]) + "'");
    }
  }
  if (!ended) Fail(path, "no end_header: the header is cut off");
  if (format.empty()) Fail(path, "no format line");
  info.format = "ply " + format;
  const auto vertex_it = std::find_if(elements.begin(), elements.end(),
                                      [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex_it == elements.end() || vertex_it->count == 0) {
    Fail(path, "no vertices (a PLY of faces only has no points to read)");
  }
  const PlyElement& vertex = *vertex_it;
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, r = -1, g = -1, b = -1;
  for (std::size_t k = 0; k < vertex.properties.size(); ++k) {
    const PlyProperty& p = vertex.properties[k];
    info.fields.push_back(p.name);
    int* slot = p.name == "x"                                      ? &x
                : p.name == "y"                                    ? &y
                : p.name == "z"                                    ? &z
                : p.name == "nx"                                   ? &nx
                : p.name == "ny"                                   ? &ny
                : p.name == "nz"                                   ? &nz
                : (p.name == "red" || p.name == "diffuse_red")     ? &r
                : (p.name == "green" || p.name == "diffuse_green") ? &g
                : (p.name == "blue" || p.name == "diffuse_blue")   ? &b
                                                                   : nullptr;
    if (slot && p.list) Fail(path, "vertex property " + p.name + " is a list");
    if (slot) *slot = static_cast<int>(k);
  }
  if (x < 0 || y < 0 || z < 0) Fail(path, "the vertex element has no x, y and z");
  const bool normals = nx >= 0 && ny >= 0 && nz >= 0, colors = r >= 0 && g >= 0 && b >= 0;
  info.width = vertex.count;
  RawCloud raw;
  raw.points.resize(vertex.count);
  if (normals) raw.normals.resize(vertex.count);
  if (colors) raw.colors.resize(vertex.count);
  std::vector<double> values;
  // One vertex's property values, in order, into `values`.
  auto store = [&](std::size_t i) {
    raw.points[i] = Eigen::Vector3f(values[x], values[y], values[z]);
    if (normals) raw.normals[i] = Eigen::Vector3f(values[nx], values[ny], values[nz]);
    if (colors) {
      auto c = [&](int k) { return static_cast<std::uint8_t>(std::clamp(values[k], 0.0, 255.0)); };
      raw.colors[i] = Rgb(c(r), c(g), c(b));
    }
  };
  if (format == "ascii") {
    for (const PlyElement& e : elements) {
      const bool is_vertex = &e == &vertex;
      for (std::size_t i = 0; i < e.count; ++i) {
        if (pos >= text.size()) {
          Fail(path, "element " + e.name + ": " + std::to_string(i) + " of " +
                         std::to_string(e.count) + " read before the file ends");
        }
        const std::vector<std::string_view> t = Tokens(NextLine(text, pos));
        if (!is_vertex) continue;
        values.clear();
        std::size_t at = 0;
        for (const PlyProperty& p : e.properties) {
          auto next = [&]() {
            if (at >= t.size()) Fail(path, "vertex " + std::to_string(i) + ": too few values");
            const std::optional<double> v = ParseNumber(t[at++]);
            if (!v)
              Fail(path, "vertex " + std::to_string(i) + ": '" + std::string(t[at - 1]) +
                             "' is not a number");
            return *v;
          };
          if (p.list) {
            const double n = next();
            for (int k = 0; k < static_cast<int>(n); ++k) next();
            values.push_back(0.0);
          } else {
            values.push_back(next());
          }
        }
        if (at != t.size()) {
          Fail(path, "vertex " + std::to_string(i) + ": " + std::to_string(t.size()) +
                         " values, its properties take " + std::to_string(at));
        }
        store(i);
      }
      if (is_vertex) break;  // nothing after the vertices is needed
    }
  } else {
    const bool swap = format == "binary_big_endian";
    const auto* data = reinterpret_cast<const unsigned char*>(text.data());
    std::size_t at = pos;
    // The element's name and index only when it fails (a string per vertex would be most
    // of the read's time).
    auto need = [&](std::size_t n, const PlyElement& e, std::size_t i) {
      if (text.size() - at < n) {
        Fail(path, "element " + e.name + " " + std::to_string(i) + ": the file ends at byte " +
                       std::to_string(text.size()));
      }
    };
    for (const PlyElement& e : elements) {
      const bool is_vertex = &e == &vertex;
      for (std::size_t i = 0; i < e.count; ++i) {
        values.clear();
        for (const PlyProperty& p : e.properties) {
          if (p.list) {
            need(p.count.size, e, i);
            const double n = Decode(data + at, p.count, swap);
            at += p.count.size;
            if (n < 0) {
              Fail(path,
                   "element " + e.name + " " + std::to_string(i) + ": a list of negative length");
            }
            const std::size_t bytes = static_cast<std::size_t>(n) * p.scalar.size;
            need(bytes, e, i);
            at += bytes;
            values.push_back(0.0);
          } else {
            need(p.scalar.size, e, i);
            values.push_back(Decode(data + at, p.scalar, swap));
            at += p.scalar.size;
          }
        }
        if (is_vertex) store(i);
      }
      if (is_vertex) break;
    }
  }
  PointCloud cloud = Finish(path, std::move(raw), info);
  if (info_out) *info_out = info;
  return cloud;
}

PointCloud ReadXyz(const std::string& path, CloudFileInfo* info_out) {
  const std::string text = ReadAll(path);
  CloudFileInfo info;
  info.bytes = text.size();
  info.format = "xyz";
  info.fields = {"x", "y", "z"};
  RawCloud raw;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::string_view line = NextLine(text, pos);
    ++line_no;
    const std::vector<std::string_view> t = Tokens(line, /*commas=*/true);
    if (t.empty() || t[0][0] == '#' || t[0][0] == '/') continue;
    if (t.size() < 3) {
      Fail(path, "line " + std::to_string(line_no) + ": " + std::to_string(t.size()) +
                     " values, expected x y z");
    }
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) {
      const std::optional<double> v = ParseNumber(t[a]);
      if (!v) {
        Fail(path,
             "line " + std::to_string(line_no) + ": '" + std::string(t[a]) + "' is not a number");
      }
      p[a] = static_cast<float>(*v);
    }
    raw.points.push_back(p);
  }
  info.width = raw.points.size();
  PointCloud cloud = Finish(path, std::move(raw), info);
  if (info_out) *info_out = info;
  return cloud;
}

PointCloud ReadCloud(const std::string& path, CloudFileInfo* info) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".pcd") return ReadPcd(path, info);
  if (ext == ".ply") return ReadPly(path, info);
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts") return ReadXyz(path, info);
  Fail(path, "unknown extension '" + ext + "' (expected .pcd, .ply, .xyz, .txt or .pts)");
}

void WritePcd(const std::string& path, const PointCloud& cloud, PcdData data) {
  CheckCloud(cloud, path.c_str());
  const bool rgb = cloud.has_colors(), normals = cloud.has_normals();
  std::ostringstream out;
  out.precision(9);
  const int n = 3 + rgb + 3 * normals;
  out << "# .PCD v0.7 - twinbench\nVERSION 0.7\nFIELDS x y z" << (rgb ? " rgb" : "")
      << (normals ? " normal_x normal_y normal_z" : "") << "\nSIZE";
  for (int k = 0; k < n; ++k) out << " 4";
  out << "\nTYPE F F F" << (rgb ? " U" : "") << (normals ? " F F F" : "") << "\nCOUNT";
  for (int k = 0; k < n; ++k) out << " 1";
  out << "\nWIDTH " << cloud.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << cloud.size() << "\nDATA "
      << (data == PcdData::kAscii    ? "ascii"
          : data == PcdData::kBinary ? "binary"
                                     : "binary_compressed")
      << "\n";
  if (data == PcdData::kAscii) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.points[i];
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (rgb) out << ' ' << PackRgb(cloud.colors[i]);
      if (normals) {
        const auto& q = cloud.normals[i];
        out << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
      }
      out << '\n';
    }
    WriteFileAtomically(path, out.str());
    return;
  }
  // Row-major point records, or (compressed) one column per field.
  const std::size_t count = cloud.size(), bytes = count * 4 * n;
  std::string rows(bytes, '\0');
  auto put = [&](std::size_t i, int field, const void* v) {
    const std::size_t at = data == PcdData::kBinary ? (i * n + field) * 4 : (field * count + i) * 4;
    std::memcpy(rows.data() + at, v, 4);
  };
  for (std::size_t i = 0; i < count; ++i) {
    for (int a = 0; a < 3; ++a) put(i, a, &cloud.points[i][a]);
    if (rgb) {
      const std::uint32_t c = PackRgb(cloud.colors[i]);
      put(i, 3, &c);
    }
    if (normals) {
      for (int a = 0; a < 3; ++a) put(i, 3 + rgb + a, &cloud.normals[i][a]);
    }
  }
  std::string text = out.str();
  if (data == PcdData::kBinary) {
    text += rows;
  } else {
    // liblzf needs room for incompressible data; a little more than the input always does.
    std::string packed(bytes + bytes / 16 + 64, '\0');
    const unsigned int size =
        bytes == 0 ? 0
                   : lzf_compress(rows.data(), static_cast<unsigned int>(bytes), packed.data(),
                                  static_cast<unsigned int>(packed.size()));
    if (bytes > 0 && size == 0) throw std::runtime_error(path + ": LZF compression failed");
    const std::uint32_t sizes[2] = {size, static_cast<std::uint32_t>(bytes)};
    text.append(reinterpret_cast<const char*>(sizes), 8);
    text.append(packed.data(), size);
  }
  WriteFileAtomically(path, text);
}

void WritePly(const std::string& path, const PointCloud& cloud, bool binary) {
  CheckCloud(cloud, path.c_str());
  const bool rgb = cloud.has_colors(), normals = cloud.has_normals();
  std::ostringstream out;
  out.precision(9);
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii")
      << " 1.0\ncomment twinbench\nelement vertex " << cloud.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (rgb) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    if (binary) {
      out.write(reinterpret_cast<const char*>(p.data()), 12);
      if (normals) out.write(reinterpret_cast<const char*>(cloud.normals[i].data()), 12);
      if (rgb) out.write(reinterpret_cast<const char*>(cloud.colors[i].data()), 3);
      continue;
    }
    out << p.x() << ' ' << p.y() << ' ' << p.z();
    if (normals) {
      const auto& q = cloud.normals[i];
      out << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
    }
    if (rgb) {
      out << ' ' << int(cloud.colors[i][0]) << ' ' << int(cloud.colors[i][1]) << ' '
          << int(cloud.colors[i][2]);
    }
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

void WriteCloud(const std::string& path, const PointCloud& cloud) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".pcd") return WritePcd(path, cloud, PcdData::kBinary);
  if (ext == ".ply") return WritePly(path, cloud, /*binary=*/true);
  if (ext == ".xyz") {
    std::ostringstream out;
    out.precision(9);
    for (const auto& p : cloud.points) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    WriteFileAtomically(path, out.str());
    return;
  }
  throw std::runtime_error(path + ": cannot write a cloud as '" + ext +
                           "' (expected .pcd, .ply or .xyz)");
}

}  // namespace twinbench
