#include "bsvr/io/MapServer.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "AtomicFile.h"
#include "FileBytes.h"

namespace bsvr::io {
namespace {

constexpr std::string_view kYaml = "io::readMapYaml()";
constexpr std::string_view kPgm = "io::readPgmGrid()";
constexpr std::string_view kWrite = "io::writeMapYaml()";

struct Pgm {
  int width = 0, height = 0, maxval = 255;
  std::vector<std::uint8_t> pixels;  // row 0 = top
};

// Header tokens of a PGM: whitespace separated, '#' starts a comment up to the end of the line.
bool nextToken(const std::vector<std::uint8_t>& b, std::size_t& pos, std::string& tok) {
  tok.clear();
  while (pos < b.size()) {
    if (b[pos] == '#') {
      while (pos < b.size() && b[pos] != '\n') ++pos;
    } else if (std::isspace(b[pos])) {
      ++pos;
    } else {
      break;
    }
  }
  while (pos < b.size() && !std::isspace(b[pos]) && b[pos] != '#') tok.push_back(static_cast<char>(b[pos++]));
  return !tok.empty();
}

bool parseInt(const std::string& s, long& v) {
  if (s.empty() || s.size() > 12) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  v = std::stol(s);
  return true;
}

core::Result<Pgm> readPgm(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto bytes = detail::readFileBytes(path, kPgm);
  if (!bytes) return bytes.error();
  const auto& b = *bytes;
  if (b.size() < 2 || b[0] != 'P' || (b[1] != '2' && b[1] != '5'))
    return core::fail("{}: {}: not a PGM image (magic must be 'P2' or 'P5')", kPgm, file);
  const bool ascii = b[1] == '2';
  std::size_t pos = 2;
  long dims[3] = {0, 0, 0};
  const char* names[3] = {"width", "height", "maxval"};
  std::string tok;
  for (int i = 0; i < 3; ++i) {
    if (!nextToken(b, pos, tok)) return core::fail("{}: {}: header ends before {}", kPgm, file, names[i]);
    if (!parseInt(tok, dims[i]) || dims[i] <= 0)
      return core::fail("{}: {}: header {} '{}' is not a positive integer", kPgm, file, names[i], tok);
  }
  if (dims[2] > 255)
    return core::fail("{}: {}: maxval {} is above 255 (16-bit maps are not supported)", kPgm, file, dims[2]);
  if (dims[0] > 100000 || dims[1] > 100000)
    return core::fail("{}: {}: size {}x{} is implausibly large", kPgm, file, dims[0], dims[1]);
  Pgm pgm;
  pgm.width = static_cast<int>(dims[0]);
  pgm.height = static_cast<int>(dims[1]);
  pgm.maxval = static_cast<int>(dims[2]);
  const std::size_t n = static_cast<std::size_t>(pgm.width) * pgm.height;
  if (!ascii) {
    if (pos >= b.size() || !std::isspace(b[pos]))
      return core::fail("{}: {}: no pixel data after the header", kPgm, file);
    ++pos;  // exactly one whitespace byte separates maxval and the raster
    const std::size_t have = b.size() - pos;
    if (have != n)
      return core::fail("{}: {}: pixel data has {} bytes, but the header says {}x{} = {}", kPgm, file, have,
                        pgm.width, pgm.height, n);
    pgm.pixels.assign(b.begin() + static_cast<std::ptrdiff_t>(pos), b.end());
  } else {
    pgm.pixels.reserve(std::min(n, b.size() / 2 + 1));
    while (nextToken(b, pos, tok)) {
      long v = 0;
      if (!parseInt(tok, v))
        return core::fail("{}: {}: pixel {} value '{}' is not a non-negative integer", kPgm, file,
                          pgm.pixels.size(), tok);
      if (pgm.pixels.size() >= n)
        return core::fail("{}: {}: more pixel values than the header's {}x{} = {}", kPgm, file, pgm.width,
                          pgm.height, n);
      pgm.pixels.push_back(static_cast<std::uint8_t>(std::min<long>(v, 255)));
      if (v > pgm.maxval)
        return core::fail("{}: {}: pixel {} value {} exceeds maxval {}", kPgm, file, pgm.pixels.size() - 1, v,
                          pgm.maxval);
    }
    if (pgm.pixels.size() != n)
      return core::fail("{}: {}: pixel data has {} values, but the header says {}x{} = {}", kPgm, file,
                        pgm.pixels.size(), pgm.width, pgm.height, n);
  }
  if (pgm.maxval != 255)
    for (auto& v : pgm.pixels) v = static_cast<std::uint8_t>(std::lround(v * 255.0 / pgm.maxval));
  return pgm;
}

template <class T>
core::Result<T> field(const YAML::Node& root, const char* name, const std::string& file) {
  const YAML::Node n = root[name];
  if (!n) return core::fail("{}: {}: field '{}' missing", kYaml, file, name);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    return core::fail("{}: {}: field '{}' has an invalid value (line {})", kYaml, file, name, n.Mark().line + 1);
  }
}

}  // namespace

core::Result<MapMetadata> readMapMetadata(const std::filesystem::path& yaml, std::filesystem::path* image) {
  const std::string file = yaml.string();
  auto text = detail::readFileText(yaml, kYaml);
  if (!text) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return core::fail("{}: {}: YAML syntax error at line {}: {}", kYaml, file, e.mark.line + 1, e.msg);
  }
  if (!root.IsMap()) return core::fail("{}: {}: not a YAML mapping", kYaml, file);
  MapMetadata meta;
  auto img = field<std::string>(root, "image", file);
  if (!img) return img.error();
  auto res = field<double>(root, "resolution", file);
  if (!res) return res.error();
  if (!(*res > 0) || !std::isfinite(*res))
    return core::fail("{}: {}: field 'resolution' must be positive, got {}", kYaml, file, *res);
  meta.resolution = *res;
  auto origin = field<std::vector<double>>(root, "origin", file);
  if (!origin) return origin.error();
  if (origin->size() != 3)
    return core::fail("{}: {}: field 'origin' must be [x, y, yaw], got {} values", kYaml, file, origin->size());
  meta.originX = (*origin)[0];
  meta.originY = (*origin)[1];
  meta.originYaw = (*origin)[2];
  if (root["negate"]) {
    try {
      meta.negate = root["negate"].as<int>() != 0;
    } catch (const YAML::Exception&) {
      auto neg = field<bool>(root, "negate", file);
      if (!neg) return neg.error();
      meta.negate = *neg;
    }
  }
  if (root["occupied_thresh"]) {
    auto v = field<double>(root, "occupied_thresh", file);
    if (!v) return v.error();
    meta.occupiedThresh = *v;
  }
  if (root["free_thresh"]) {
    auto v = field<double>(root, "free_thresh", file);
    if (!v) return v.error();
    meta.freeThresh = *v;
  }
  if (!(meta.freeThresh >= 0 && meta.freeThresh <= meta.occupiedThresh && meta.occupiedThresh <= 1))
    return core::fail("{}: {}: thresholds must satisfy 0 <= free_thresh ({}) <= occupied_thresh ({}) <= 1", kYaml,
                      file, meta.freeThresh, meta.occupiedThresh);
  if (root["mode"]) {
    auto m = field<std::string>(root, "mode", file);
    if (!m) return m.error();
    if (*m == "trinary") meta.mode = MapMode::Trinary;
    else if (*m == "scale") meta.mode = MapMode::Scale;
    else if (*m == "raw") meta.mode = MapMode::Raw;
    else return core::fail("{}: {}: field 'mode' is '{}', need trinary, scale or raw", kYaml, file, *m);
  }
  if (image) {
    std::filesystem::path p(*img);
    *image = p.is_absolute() ? p : yaml.parent_path() / p;
  }
  return meta;
}

core::Result<core::OccupancyGrid> readPgmGrid(const std::filesystem::path& pgmPath, const MapMetadata& meta) {
  if (!(meta.resolution > 0) || !std::isfinite(meta.resolution))
    return core::fail("{}: {}: resolution must be positive, got {}", kPgm, pgmPath.string(), meta.resolution);
  auto pgm = readPgm(pgmPath);
  if (!pgm) return pgm.error();
  core::OccupancyGrid grid(pgm->width, pgm->height, meta.resolution,
                           core::Pose::fromXYYaw(meta.originX, meta.originY, meta.originYaw));
  grid.occupiedThresh = meta.occupiedThresh;
  grid.freeThresh = meta.freeThresh;
  for (int row = 0; row < pgm->height; ++row) {
    const int y = pgm->height - 1 - row;  // image top row = grid top row
    for (int x = 0; x < pgm->width; ++x) {
      int v = pgm->pixels[static_cast<std::size_t>(row) * pgm->width + x];
      if (meta.negate) v = 255 - v;
      if (meta.mode == MapMode::Raw) {  // value is the occupancy percentage, > 100 = unknown
        if (v <= 100) grid.setProbability(x, y, v / 100.0);
        else grid.setLogOdds(x, y, 0.0f);
        continue;
      }
      const double p = (255 - v) / 255.0;
      if (meta.mode == MapMode::Trinary && p <= meta.occupiedThresh && p >= meta.freeThresh)
        grid.setLogOdds(x, y, 0.0f);  // unknown: the prior
      else
        grid.setProbability(x, y, p);
    }
  }
  return grid;
}

core::Result<core::OccupancyGrid> readMapYaml(const std::filesystem::path& yaml) {
  std::filesystem::path image;
  auto meta = readMapMetadata(yaml, &image);
  if (!meta) return meta.error();
  std::error_code ec;
  if (!std::filesystem::exists(image, ec))
    return core::fail("{}: {}: image '{}' not found", kYaml, yaml.string(), image.string());
  const std::string ext = detail::lowerExtension(image);
  if (ext != ".pgm")
    return core::fail("{}: {}: image '{}' is not a PGM (only .pgm map images are supported)", kYaml, yaml.string(),
                      image.string());
  return readPgmGrid(image, *meta);
}

core::Status writeMapYaml(const core::OccupancyGrid& grid, const std::filesystem::path& yaml) {
  if (grid.empty()) return core::fail("{}: {}: grid is empty", kWrite, yaml.string());
  const std::filesystem::path pgmPath = yaml.parent_path() / (yaml.stem().string() + ".pgm");
  // 0/254/205 are map_server's trinary values; 205 (p = 0.196) only reads back as unknown when it
  // lies between the thresholds, so other thresholds get the grey level in the middle of the band.
  const auto pixelP = [](int v) { return (255 - v) / 255.0; };
  int unknownValue = 205;
  if (!(pixelP(205) >= grid.freeThresh && pixelP(205) <= grid.occupiedThresh))
    unknownValue = static_cast<int>(std::lround(255.0 * (1.0 - 0.5 * (grid.freeThresh + grid.occupiedThresh))));
  if (!(pixelP(0) > grid.occupiedThresh && pixelP(254) < grid.freeThresh &&
        pixelP(unknownValue) >= grid.freeThresh && pixelP(unknownValue) <= grid.occupiedThresh))
    return core::fail("{}: {}: thresholds free {} / occupied {} leave no room for a trinary map", kWrite,
                      yaml.string(), grid.freeThresh, grid.occupiedThresh);
  std::vector<std::uint8_t> pgm;
  const std::string header = fmt::format("P5\n# bsvr occupancy grid\n{} {}\n255\n", grid.width(), grid.height());
  pgm.reserve(header.size() + grid.cellCount());
  pgm.insert(pgm.end(), header.begin(), header.end());
  for (int row = 0; row < grid.height(); ++row) {
    const int y = grid.height() - 1 - row;
    for (int x = 0; x < grid.width(); ++x) {
      switch (grid.state(x, y)) {
        case core::CellState::Occupied: pgm.push_back(0); break;
        case core::CellState::Free: pgm.push_back(254); break;
        case core::CellState::Unknown: pgm.push_back(static_cast<std::uint8_t>(unknownValue)); break;
      }
    }
  }
  const core::Pose& o = grid.origin();
  std::string imageName = pgmPath.filename().string();
  std::string quoted;
  for (char c : imageName) {
    if (c == '"' || c == '\\') quoted.push_back('\\');
    quoted.push_back(c);
  }
  const std::string text = fmt::format(
      "image: \"{}\"\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: {}\nfree_thresh: {}\n"
      "mode: trinary\n",
      quoted, grid.resolution(), o.translation().x, o.translation().y, o.yaw(), grid.occupiedThresh,
      grid.freeThresh);
  detail::AtomicFileSet out(kWrite);
  if (auto s = out.add(pgmPath, pgm.data(), pgm.size()); !s) return s;
  if (auto s = out.add(yaml, text.data(), text.size()); !s) return s;
  return out.commit();
}

}  // namespace bsvr::io
