#include "bsvr/io/Tum.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <tuple>

#include "AtomicFile.h"
#include "FileBytes.h"

namespace bsvr::io {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool parseDouble(std::string_view s, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

// Calls fn(lineNumber, line) for every non-blank, non-comment line.
template <class Fn>
core::Status forEachLine(const std::string& text, Fn&& fn) {
  std::size_t pos = 0;
  int lineNo = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++lineNo;
    const std::string_view line = trim(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    if (auto s = fn(lineNo, line); !s) return s;
  }
  return {};
}

std::vector<std::string_view> splitWs(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == ',')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != ',') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

core::Result<std::vector<TumEntry>> readList(const std::filesystem::path& path, std::string_view fn) {
  const std::string file = path.string();
  auto text = detail::readFileText(path, fn);
  if (!text) return text.error();
  std::vector<TumEntry> out;
  auto s = forEachLine(*text, [&](int lineNo, std::string_view line) -> core::Status {
    const auto sp = line.find_first_of(" \t");
    TumEntry e;
    if (!parseDouble(line.substr(0, sp), e.timestamp))
      return core::fail("{}: {}: line {}: timestamp '{}' is not a number", fn, file, lineNo, line.substr(0, sp));
    if (sp == std::string_view::npos || trim(line.substr(sp)).empty())
      return core::fail("{}: {}: line {}: missing value after the timestamp", fn, file, lineNo);
    e.value = std::string(trim(line.substr(sp)));
    out.push_back(std::move(e));
    return {};
  });
  if (!s) return s.error();
  return out;
}

}  // namespace

core::Result<std::vector<TumEntry>> readTumList(const std::filesystem::path& path) {
  return readList(path, "io::readTumList()");
}

core::Status writeTumList(const std::filesystem::path& path, const std::vector<TumEntry>& entries,
                          std::string_view headerComment) {
  std::string text;
  std::size_t pos = 0;
  while (!headerComment.empty() && pos <= headerComment.size()) {
    std::size_t end = headerComment.find('\n', pos);
    if (end == std::string_view::npos) end = headerComment.size();
    text += fmt::format("# {}\n", headerComment.substr(pos, end - pos));
    pos = end + 1;
  }
  for (const auto& e : entries) {
    if (e.value.find('\n') != std::string::npos)
      return core::fail("io::writeTumList(): {}: value '{}' contains a line break", path.string(), e.value);
    text += fmt::format("{:.6f} {}\n", e.timestamp, e.value);
  }
  return detail::writeFileAtomic(path, text.data(), text.size(), "io::writeTumList()");
}

core::Result<std::vector<TumPose>> readTumTrajectory(const std::filesystem::path& path) {
  constexpr std::string_view fn = "io::readTumTrajectory()";
  const std::string file = path.string();
  auto text = detail::readFileText(path, fn);
  if (!text) return text.error();
  std::vector<TumPose> out;
  auto s = forEachLine(*text, [&](int lineNo, std::string_view line) -> core::Status {
    const auto tok = splitWs(line);
    if (tok.size() != 8)
      return core::fail("{}: {}: line {}: expected 8 values 'timestamp tx ty tz qx qy qz qw', got {}", fn, file,
                        lineNo, tok.size());
    double v[8];
    for (int i = 0; i < 8; ++i)
      if (!parseDouble(tok[i], v[i]))
        return core::fail("{}: {}: line {}: value {} '{}' is not a number", fn, file, lineNo, i + 1, tok[i]);
    const glm::dquat q(v[7], v[4], v[5], v[6]);
    const double norm = glm::length(q);
    if (!(norm > 1e-9))
      return core::fail("{}: {}: line {}: quaternion has zero length", fn, file, lineNo);
    out.push_back({v[0], core::Pose(q / norm, glm::dvec3(v[1], v[2], v[3]))});
    return {};
  });
  if (!s) return s.error();
  return out;
}

core::Status writeTumTrajectory(const std::filesystem::path& path, const std::vector<TumPose>& poses) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) {
    const auto& t = p.pose.translation();
    const auto& q = p.pose.rotation();
    text += fmt::format("{:.6f} {} {} {} {} {} {} {}\n", p.timestamp, t.x, t.y, t.z, q.x, q.y, q.z, q.w);
  }
  return detail::writeFileAtomic(path, text.data(), text.size(), "io::writeTumTrajectory()");
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& a,
                                                           const std::vector<double>& b, double maxDifference,
                                                           double offset) {
  // As associate.py: candidates (diff, a, b) sorted as tuples, taken greedily, then sorted by a.
  std::vector<std::tuple<double, double, double, std::size_t, std::size_t>> candidates;
  std::vector<double> bs(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) bs[j] = b[j] + offset;
  std::vector<std::size_t> order(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) order[j] = j;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return bs[x] < bs[y]; });
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Only b within the window can qualify; binary search keeps this O(n log n) for long lists.
    auto lo = std::lower_bound(order.begin(), order.end(), a[i] - maxDifference,
                               [&](std::size_t j, double v) { return bs[j] < v; });
    for (auto it = lo; it != order.end() && bs[*it] <= a[i] + maxDifference; ++it) {
      const double d = std::abs(a[i] - bs[*it]);
      if (d < maxDifference) candidates.emplace_back(d, a[i], b[*it], i, *it);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> usedA(a.size(), false), usedB(b.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [d, ta, tb, i, j] : candidates) {
    if (usedA[i] || usedB[j]) continue;
    usedA[i] = usedB[j] = true;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end(), [&](const auto& x, const auto& y) {
    return std::tie(a[x.first], b[x.second], x.first) < std::tie(a[y.first], b[y.second], y.first);
  });
  return out;
}

core::Result<TumSequence> readTumSequence(const std::filesystem::path& dir, double maxDifference) {
  constexpr std::string_view fn = "io::readTumSequence()";
  TumSequence seq;
  seq.dir = dir;
  std::vector<TumEntry> lists[2];
  const char* names[2] = {"rgb.txt", "depth.txt"};
  for (int k = 0; k < 2; ++k) {
    const auto listPath = dir / names[k];
    auto list = readList(listPath, fn);
    if (!list) return list.error();
    // Line numbers for messages: re-scan the text so the reported line is the file's own.
    auto text = detail::readFileText(listPath, fn);
    if (!text) return text.error();
    std::size_t index = 0;
    auto s = forEachLine(*text, [&](int lineNo, std::string_view) -> core::Status {
      const auto& e = (*list)[index++];
      std::error_code ec;
      if (!std::filesystem::exists(dir / e.value, ec))
        return core::fail("{}: {}: line {}: file '{}' not found", fn, listPath.string(), lineNo,
                          (dir / e.value).string());
      return {};
    });
    if (!s) return s.error();
    lists[k] = std::move(list).value();
  }
  const auto gtPath = dir / "groundtruth.txt";
  std::error_code ec;
  if (std::filesystem::exists(gtPath, ec)) {
    auto gt = readTumTrajectory(gtPath);
    if (!gt) return gt.error();
    seq.groundTruth = std::move(gt).value();
  }
  std::vector<double> ta, tb;
  for (const auto& e : lists[0]) ta.push_back(e.timestamp);
  for (const auto& e : lists[1]) tb.push_back(e.timestamp);
  for (const auto& [i, j] : associate(ta, tb, maxDifference)) {
    seq.frames.push_back({ta[i], tb[j], dir / lists[0][i].value, dir / lists[1][j].value});
  }
  if (seq.frames.empty())
    return core::fail("{}: {}: no rgb/depth pair within {} s of each other", fn, dir.string(), maxDifference);
  return seq;
}

}  // namespace bsvr::io
