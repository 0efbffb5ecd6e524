// PLY point clouds, hand-written (Debian has no PLY library). The header is parsed line by line;
// the binary vertex block is read with one fread and decoded from memory, which keeps 10 M points
// well under two seconds. ASCII is parsed line by line so that errors can name the line.
#include "bsvr/io/Ply.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "AtomicFile.h"

namespace bsvr::io {
namespace {

constexpr std::string_view kRead = "io::readPly()";
constexpr std::string_view kWrite = "io::writePly()";

enum class Type : std::uint8_t { I8, U8, I16, U16, I32, U32, F32, F64 };

std::optional<Type> parseType(std::string_view s) {
  if (s == "char" || s == "int8") return Type::I8;
  if (s == "uchar" || s == "uint8") return Type::U8;
  if (s == "short" || s == "int16") return Type::I16;
  if (s == "ushort" || s == "uint16") return Type::U16;
  if (s == "int" || s == "int32") return Type::I32;
  if (s == "uint" || s == "uint32") return Type::U32;
  if (s == "float" || s == "float32") return Type::F32;
  if (s == "double" || s == "float64") return Type::F64;
  return std::nullopt;
}

std::size_t typeSize(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 0;
}

bool isFloatType(Type t) { return t == Type::F32 || t == Type::F64; }

struct Property {
  std::string name;
  Type type = Type::F32;
  bool isList = false;
  Type countType = Type::U8;
  std::size_t offset = 0;  // in a binary record (fixed-size elements only)
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
  bool hasList() const {
    return std::any_of(properties.begin(), properties.end(), [](const Property& p) { return p.isList; });
  }
  std::size_t recordSize() const {
    std::size_t s = 0;
    for (const auto& p : properties) s += typeSize(p.type);
    return s;
  }
  int find(std::string_view n) const {
    for (std::size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

template <class T>
T loadSwapped(const std::uint8_t* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    std::uint8_t b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

inline double loadValue(const std::uint8_t* p, Type t, bool swap) {
  switch (t) {
    case Type::I8: return static_cast<std::int8_t>(*p);
    case Type::U8: return *p;
    case Type::I16: return loadSwapped<std::int16_t>(p, swap);
    case Type::U16: return loadSwapped<std::uint16_t>(p, swap);
    case Type::I32: return loadSwapped<std::int32_t>(p, swap);
    case Type::U32: return loadSwapped<std::uint32_t>(p, swap);
    case Type::F32: return loadSwapped<float>(p, swap);
    case Type::F64: return loadSwapped<double>(p, swap);
  }
  return 0.0;
}

inline std::uint8_t toColor(double v, Type t) {
  if (isFloatType(t)) return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
  if (t == Type::U16) return static_cast<std::uint8_t>(static_cast<unsigned>(v) >> 8);
  return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
}

enum class Format { Ascii, BinaryLE, BinaryBE };

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  int lines = 0;  // number of header lines (for ASCII line numbers)
};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool readLine(std::FILE* f, std::string& line) {
  line.clear();
  int c;
  while ((c = std::fgetc(f)) != EOF) {
    if (c == '\n') return true;
    line.push_back(static_cast<char>(c));
    if (line.size() > 65536) return true;  // not a header line; the caller reports it
  }
  return !line.empty();
}

core::Result<Header> parseHeader(std::FILE* f, const std::string& file) {
  Header h;
  std::string line;
  if (!readLine(f, line) || (line != "ply" && line != "ply\r"))
    return core::fail("{}: {}: missing 'ply' magic on the first line (not a PLY file)", kRead, file);
  h.lines = 1;
  bool haveFormat = false;
  for (;;) {
    if (!readLine(f, line))
      return core::fail("{}: {}: header ends without 'end_header' after line {}", kRead, file, h.lines);
    ++h.lines;
    const auto tok = split(line);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (tok.size() < 2) return core::fail("{}: {}: header line {}: 'format' without a value", kRead, file, h.lines);
      if (tok[1] == "ascii") h.format = Format::Ascii;
      else if (tok[1] == "binary_little_endian") h.format = Format::BinaryLE;
      else if (tok[1] == "binary_big_endian") h.format = Format::BinaryBE;
      else
        return core::fail("{}: {}: header line {}: unknown format '{}' (need ascii, binary_little_endian or "
                          "binary_big_endian)",
                          kRead, file, h.lines, tok[1]);
      haveFormat = true;
    } else if (key == "element") {
      if (tok.size() != 3)
        return core::fail("{}: {}: header line {}: malformed element line '{}'", kRead, file, h.lines, line);
      Element e;
      e.name = std::string(tok[1]);
      const auto [p, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
      if (ec != std::errc() || p != tok[2].data() + tok[2].size())
        return core::fail("{}: {}: header line {}: element '{}' count '{}' is not a non-negative integer", kRead,
                          file, h.lines, e.name, tok[2]);
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty())
        return core::fail("{}: {}: header line {}: property before any element", kRead, file, h.lines);
      Property prop;
      if (tok.size() == 5 && tok[1] == "list") {
        const auto ct = parseType(tok[2]);
        const auto it = parseType(tok[3]);
        if (!ct || !it || isFloatType(*ct))
          return core::fail("{}: {}: header line {}: bad list property types '{} {}'", kRead, file, h.lines,
                            tok[2], tok[3]);
        prop.isList = true;
        prop.countType = *ct;
        prop.type = *it;
        prop.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        const auto t = parseType(tok[1]);
        if (!t)
          return core::fail("{}: {}: header line {}: unknown property type '{}'", kRead, file, h.lines, tok[1]);
        prop.type = *t;
        prop.name = std::string(tok[2]);
      } else {
        return core::fail("{}: {}: header line {}: malformed property line '{}'", kRead, file, h.lines, line);
      }
      h.elements.back().properties.push_back(std::move(prop));
    } else {
      return core::fail("{}: {}: header line {}: unexpected '{}'", kRead, file, h.lines, std::string(key));
    }
  }
  if (!haveFormat) return core::fail("{}: {}: header has no 'format' line", kRead, file);
  return h;
}

struct VertexLayout {
  int x = -1, y = -1, z = -1, r = -1, g = -1, b = -1, nx = -1, ny = -1, nz = -1;
  bool colors() const { return r >= 0 && g >= 0 && b >= 0; }
  bool normals() const { return nx >= 0 && ny >= 0 && nz >= 0; }
};

VertexLayout layoutOf(const Element& v) {
  VertexLayout l;
  l.x = v.find("x");
  l.y = v.find("y");
  l.z = v.find("z");
  l.r = v.find("red") >= 0 ? v.find("red") : v.find("diffuse_red");
  l.g = v.find("green") >= 0 ? v.find("green") : v.find("diffuse_green");
  l.b = v.find("blue") >= 0 ? v.find("blue") : v.find("diffuse_blue");
  l.nx = v.find("nx");
  l.ny = v.find("ny");
  l.nz = v.find("nz");
  return l;
}

// Skips one element in a binary file, reading list counts when the records are not fixed-size.
core::Status skipBinaryElement(std::FILE* f, const Element& e, bool swap, const std::string& file) {
  if (!e.hasList()) {
    const std::size_t size = e.recordSize();
    if (size && e.count > static_cast<std::size_t>(std::numeric_limits<long>::max()) / size)
      return core::fail("{}: {}: element '{}' count {} is too large", kRead, file, e.name, e.count);
    const auto bytes = static_cast<long>(e.count * size);
    const long here = std::ftell(f);
    std::fseek(f, 0, SEEK_END);
    const long end = std::ftell(f);
    if (end - here < bytes || std::fseek(f, here + bytes, SEEK_SET) != 0)
      return core::fail("{}: {}: element '{}' is truncated", kRead, file, e.name);
    return {};
  }
  std::uint8_t buf[8];
  for (std::size_t i = 0; i < e.count; ++i)
    for (const auto& p : e.properties) {
      std::size_t n = 1;
      if (p.isList) {
        if (std::fread(buf, typeSize(p.countType), 1, f) != 1)
          return core::fail("{}: {}: element '{}' ends after {} of {} records", kRead, file, e.name, i, e.count);
        n = static_cast<std::size_t>(loadValue(buf, p.countType, swap));
      }
      if (n && std::fseek(f, static_cast<long>(n * typeSize(p.type)), SEEK_CUR) != 0)
        return core::fail("{}: {}: element '{}' ends after {} of {} records", kRead, file, e.name, i, e.count);
    }
  return {};
}

core::Result<core::PointCloud> readBinaryVertices(std::FILE* f, const Element& v, const VertexLayout& l, bool swap,
                                                  const std::string& file) {
  const std::size_t stride = v.recordSize();
  // Check against the bytes actually left before allocating: a corrupt count must not allocate.
  const long here = std::ftell(f);
  std::fseek(f, 0, SEEK_END);
  const long end = std::ftell(f);
  std::fseek(f, here, SEEK_SET);
  const std::size_t left = here >= 0 && end >= here ? static_cast<std::size_t>(end - here) : 0;
  if (v.count > left / stride)
    return core::fail("{}: {}: vertex block ends after {} of {} vertices", kRead, file, left / stride, v.count);
  std::vector<std::uint8_t> block(v.count * stride);
  const std::size_t got = block.empty() ? 0 : std::fread(block.data(), 1, block.size(), f);
  if (got < block.size())
    return core::fail("{}: {}: vertex block ends after {} of {} vertices", kRead, file, got / stride, v.count);
  std::size_t offset = 0;
  std::vector<std::size_t> offsets;
  for (const auto& p : v.properties) {
    offsets.push_back(offset);
    offset += typeSize(p.type);
  }
  core::PointCloud cloud;
  const bool col = l.colors(), nrm = l.normals();
  cloud.positions.resize(v.count);
  if (col) cloud.colors.resize(v.count);
  if (nrm) cloud.normals.resize(v.count);
  const auto& P = v.properties;
  const Type tx = P[l.x].type, ty = P[l.y].type, tz = P[l.z].type;
  const std::size_t ox = offsets[l.x], oy = offsets[l.y], oz = offsets[l.z];
  const bool fastXyz = !swap && tx == Type::F32 && ty == Type::F32 && tz == Type::F32 && oy == ox + 4 && oz == oy + 4;
  for (std::size_t i = 0; i < v.count; ++i) {
    const std::uint8_t* rec = block.data() + i * stride;
    if (fastXyz) {
      std::memcpy(&cloud.positions[i], rec + ox, 12);
    } else {
      cloud.positions[i] = glm::vec3(loadValue(rec + ox, tx, swap), loadValue(rec + oy, ty, swap),
                                     loadValue(rec + oz, tz, swap));
    }
    if (col)
      cloud.colors[i] = glm::u8vec3(toColor(loadValue(rec + offsets[l.r], P[l.r].type, swap), P[l.r].type),
                                    toColor(loadValue(rec + offsets[l.g], P[l.g].type, swap), P[l.g].type),
                                    toColor(loadValue(rec + offsets[l.b], P[l.b].type, swap), P[l.b].type));
    if (nrm)
      cloud.normals[i] = glm::vec3(loadValue(rec + offsets[l.nx], P[l.nx].type, swap),
                                   loadValue(rec + offsets[l.ny], P[l.ny].type, swap),
                                   loadValue(rec + offsets[l.nz], P[l.nz].type, swap));
  }
  return cloud;
}

core::Result<core::PointCloud> readAscii(std::FILE* f, const Header& h, std::size_t vertexIndex,
                                         const VertexLayout& l, const std::string& file) {
  // Rest of the file in one read; lines are then parsed in memory.
  std::string text;
  {
    char buf[1 << 16];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  }
  std::size_t pos = 0;
  int lineNo = h.lines;
  const auto nextLine = [&](std::string_view& line) {
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      line = std::string_view(text).substr(pos, end - pos);
      pos = end + 1;
      ++lineNo;
      if (line.find_first_not_of(" \t\r") != std::string_view::npos) return true;
    }
    return false;
  };
  std::string_view line;
  for (std::size_t e = 0; e < vertexIndex; ++e)
    for (std::size_t i = 0; i < h.elements[e].count; ++i)
      if (!nextLine(line))
        return core::fail("{}: {}: element '{}' ends after {} of {} records", kRead, file, h.elements[e].name, i,
                          h.elements[e].count);
  const Element& v = h.elements[vertexIndex];
  core::PointCloud cloud;
  // A vertex line has at least 6 bytes ("0 0 0\n"): never reserve more than the text can hold.
  cloud.reserve(std::min(v.count, text.size() / 6 + 1), l.colors(), l.normals());
  std::vector<double> values(v.properties.size());
  for (std::size_t i = 0; i < v.count; ++i) {
    if (!nextLine(line))
      return core::fail("{}: {}: vertex block ends after {} of {} vertices", kRead, file, i, v.count);
    const auto tok = split(line);
    if (tok.size() < v.properties.size())
      return core::fail("{}: {}: line {}: vertex {} has {} values, the header declares {} properties", kRead, file,
                        lineNo, i, tok.size(), v.properties.size());
    for (std::size_t k = 0; k < v.properties.size(); ++k) {
      std::string_view t = tok[k];
      if (!t.empty() && t[0] == '+') t.remove_prefix(1);
      const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), values[k]);
      if (ec != std::errc() || p != t.data() + t.size())
        return core::fail("{}: {}: line {}: value '{}' of property '{}' is not a number", kRead, file, lineNo,
                          tok[k], v.properties[k].name);
    }
    cloud.positions.emplace_back(values[l.x], values[l.y], values[l.z]);
    if (l.colors())
      cloud.colors.emplace_back(toColor(values[l.r], v.properties[l.r].type),
                                toColor(values[l.g], v.properties[l.g].type),
                                toColor(values[l.b], v.properties[l.b].type));
    if (l.normals()) cloud.normals.emplace_back(values[l.nx], values[l.ny], values[l.nz]);
  }
  return cloud;
}

core::Result<core::PointCloud> readPlyImpl(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return core::fail("{}: {}: file not found", kRead, file);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return core::fail("{}: {}: cannot open: {}", kRead, file, std::strerror(errno));
  auto header = parseHeader(f.get(), file);
  if (!header) return header.error();
  const Header& h = *header;
  std::size_t vi = h.elements.size();
  for (std::size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].name == "vertex") {
      vi = i;
      break;
    }
  if (vi == h.elements.size()) return core::fail("{}: {}: header has no 'vertex' element", kRead, file);
  const Element& v = h.elements[vi];
  for (const auto& p : v.properties)
    if (p.isList)
      return core::fail("{}: {}: vertex property '{}' is a list, which is not supported in point clouds", kRead,
                        file, p.name);
  const VertexLayout l = layoutOf(v);
  if (l.x < 0 || l.y < 0 || l.z < 0)
    return core::fail("{}: {}: vertex element lacks one of the properties x, y, z", kRead, file);
  for (std::size_t i = 0; i < h.elements.size(); ++i)
    if (i != vi) spdlog::debug("{}: {}: ignoring element '{}' ({} records)", kRead, file, h.elements[i].name,
                               h.elements[i].count);

  core::Result<core::PointCloud> cloud = core::PointCloud{};
  if (h.format == Format::Ascii) {
    cloud = readAscii(f.get(), h, vi, l, file);
  } else {
    const bool swap = (h.format == Format::BinaryBE) != (std::endian::native == std::endian::big);
    for (std::size_t e = 0; e < vi; ++e)
      if (auto s = skipBinaryElement(f.get(), h.elements[e], swap, file); !s) return s.error();
    cloud = readBinaryVertices(f.get(), v, l, swap, file);
  }
  if (!cloud) return cloud;
  for (std::size_t i = 0; i < cloud->positions.size(); ++i) {
    const auto& p = cloud->positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return core::fail("{}: {}: vertex {} has a non-finite position", kRead, file, i);
  }
  return cloud;
}

}  // namespace

core::Result<core::PointCloud> readPly(const std::filesystem::path& path) {
  try {
    return readPlyImpl(path);
  } catch (const std::exception& e) {  // bad_alloc on absurd sizes, never let it cross the API
    return core::fail("{}: {}: {}", kRead, path.string(), e.what());
  }
}

core::Status writePly(const core::PointCloud& cloud, const std::filesystem::path& path, PlyEncoding encoding) {
  const std::string file = path.string();
  const bool col = cloud.hasColors(), nrm = cloud.hasNormals();
  if ((col && cloud.colors.size() != cloud.size()) || (nrm && cloud.normals.size() != cloud.size()))
    return core::fail("{}: {}: colours/normals count differs from the point count {}", kWrite, file, cloud.size());
  std::string header = "ply\nformat ";
  header += encoding == PlyEncoding::Ascii                ? "ascii"
            : encoding == PlyEncoding::BinaryLittleEndian ? "binary_little_endian"
                                                          : "binary_big_endian";
  header += " 1.0\ncomment written by bsvr\n";
  header += fmt::format("element vertex {}\n", cloud.size());
  header += "property float x\nproperty float y\nproperty float z\n";
  if (nrm) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (col) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "end_header\n";

  detail::AtomicFile out(path, kWrite);
  if (auto s = out.open(); !s) return s;
  out.write(header);
  constexpr std::size_t kChunk = 1 << 16;
  if (encoding == PlyEncoding::Ascii) {
    fmt::memory_buffer buf;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.positions[i];
      fmt::format_to(std::back_inserter(buf), "{} {} {}", p.x, p.y, p.z);
      if (nrm) fmt::format_to(std::back_inserter(buf), " {} {} {}", cloud.normals[i].x, cloud.normals[i].y, cloud.normals[i].z);
      if (col) fmt::format_to(std::back_inserter(buf), " {} {} {}", cloud.colors[i].r, cloud.colors[i].g, cloud.colors[i].b);
      buf.push_back('\n');
      if (buf.size() > kChunk * 16) {
        out.write(buf.data(), buf.size());
        buf.clear();
      }
    }
    out.write(buf.data(), buf.size());
  } else {
    const bool swap = (encoding == PlyEncoding::BinaryBigEndian) != (std::endian::native == std::endian::big);
    const std::size_t stride = 12 + (nrm ? 12 : 0) + (col ? 3 : 0);
    std::vector<std::uint8_t> buf;
    buf.reserve(kChunk * stride);
    const auto putFloat = [&](float v) {
      std::uint8_t b[4];
      std::memcpy(b, &v, 4);
      if (swap) std::reverse(b, b + 4);
      buf.insert(buf.end(), b, b + 4);
    };
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.positions[i];
      putFloat(p.x), putFloat(p.y), putFloat(p.z);
      if (nrm) putFloat(cloud.normals[i].x), putFloat(cloud.normals[i].y), putFloat(cloud.normals[i].z);
      if (col) buf.insert(buf.end(), {cloud.colors[i].r, cloud.colors[i].g, cloud.colors[i].b});
      if (buf.size() >= kChunk * stride) {
        out.write(buf.data(), buf.size());
        buf.clear();
      }
    }
    out.write(buf.data(), buf.size());
  }
  return out.commit();
}

}  // namespace bsvr::io
