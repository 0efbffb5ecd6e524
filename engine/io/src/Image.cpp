#include "bsvr/io/Image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <system_error>

#include "AtomicFile.h"

namespace bsvr::io {
namespace {

// Any decoded OpenCV image -> core layout (grey, RGB or RGBA, 8 bits).
core::Result<core::ImageU8> fromMat(cv::Mat mat, std::string_view function, std::string_view what) {
  if (mat.depth() == CV_16U) {
    cv::Mat eight;
    mat.convertTo(eight, CV_8U, 1.0 / 257.0);
    mat = eight;
  } else if (mat.depth() != CV_8U) {
    return core::fail("{}: {}: unsupported pixel depth (OpenCV depth {})", function, what, mat.depth());
  }
  cv::Mat out;
  try {
    switch (mat.channels()) {
      case 1: out = mat; break;
      case 2: {  // grey + alpha (imgcodecs normally expands it to BGRA already)
        std::vector<cv::Mat> ga;
        cv::split(mat, ga);
        cv::merge(std::vector<cv::Mat>{ga[0], ga[0], ga[0], ga[1]}, out);
        break;
      }
      case 3: cv::cvtColor(mat, out, cv::COLOR_BGR2RGB); break;
      case 4: cv::cvtColor(mat, out, cv::COLOR_BGRA2RGBA); break;
      default:
        return core::fail("{}: {}: unsupported channel count {}", function, what, mat.channels());
    }
  } catch (const cv::Exception& e) {
    return core::fail("{}: {}: colour conversion failed: {}", function, what, e.what());
  }
  if (!out.isContinuous()) out = out.clone();
  core::ImageU8 image(out.cols, out.rows, out.channels());
  std::memcpy(image.data.data(), out.data, image.data.size());
  return image;
}

core::Result<cv::Mat> toMat(const core::ImageU8& image, std::string_view function, std::string_view what) {
  if (image.width <= 0 || image.height <= 0)
    return core::fail("{}: {}: image is empty", function, what);
  if (image.data.size() != static_cast<std::size_t>(image.width) * image.height * image.channels)
    return core::fail("{}: {}: pixel buffer size {} does not match {}x{}x{}", function, what,
                      image.data.size(), image.width, image.height, image.channels);
  const cv::Mat view(image.height, image.width, CV_8UC(image.channels),
                     const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat out;
  switch (image.channels) {
    case 1: out = view; break;
    case 3: cv::cvtColor(view, out, cv::COLOR_RGB2BGR); break;
    case 4: cv::cvtColor(view, out, cv::COLOR_RGBA2BGRA); break;
    default:
      return core::fail("{}: {}: cannot encode {} channels (need 1, 3 or 4)", function, what,
                        image.channels);
  }
  return out;
}

core::Result<std::vector<std::uint8_t>> encodeMatPng(const cv::Mat& mat, std::string_view function,
                                                     std::string_view what) {
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".png", mat, bytes)) return core::fail("{}: {}: PNG encoding failed", function, what);
  } catch (const cv::Exception& e) {
    return core::fail("{}: {}: PNG encoding failed: {}", function, what, e.what());
  }
  return bytes;
}

core::Result<cv::Mat> readMat(const std::filesystem::path& path, std::string_view function) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return core::fail("{}: {}: file not found", function, path.string());
  if (std::filesystem::is_directory(path, ec))
    return core::fail("{}: {}: is a directory, not an image", function, path.string());
  cv::Mat mat;
  try {
    mat = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return core::fail("{}: {}: cannot decode image: {}", function, path.string(), e.what());
  }
  if (mat.empty())
    return core::fail("{}: {}: cannot read or decode image (unreadable, corrupt or unsupported format)",
                      function, path.string());
  return mat;
}

}  // namespace

core::Result<core::ImageU8> readImage(const std::filesystem::path& path) {
  auto mat = readMat(path, "io::readImage()");
  if (!mat) return mat.error();
  return fromMat(*mat, "io::readImage()", path.string());
}

core::Result<core::ImageU8> decodeImage(const std::vector<std::uint8_t>& bytes, std::string_view what) {
  if (bytes.empty()) return core::fail("io::decodeImage(): {}: no image data", what);
  cv::Mat mat;
  try {
    mat = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return core::fail("io::decodeImage(): {}: cannot decode image: {}", what, e.what());
  }
  if (mat.empty())
    return core::fail("io::decodeImage(): {}: cannot decode image ({} bytes, corrupt or unsupported format)",
                      what, bytes.size());
  return fromMat(mat, "io::decodeImage()", what);
}

core::Result<std::vector<std::uint8_t>> encodePng(const core::ImageU8& image) {
  auto mat = toMat(image, "io::encodePng()", "image");
  if (!mat) return mat.error();
  return encodeMatPng(*mat, "io::encodePng()", "image");
}

core::Status writePng(const core::ImageU8& image, const std::filesystem::path& path) {
  auto mat = toMat(image, "io::writePng()", path.string());
  if (!mat) return mat.error();
  auto bytes = encodeMatPng(*mat, "io::writePng()", path.string());
  if (!bytes) return bytes.error();
  return detail::writeFileAtomic(path, bytes->data(), bytes->size(), "io::writePng()");
}

core::Result<core::DepthImage16> readDepthPng(const std::filesystem::path& path, double unitsPerMetre) {
  BSVR_ASSERT(unitsPerMetre > 0, "io::readDepthPng(): unitsPerMetre must be positive");
  auto mat = readMat(path, "io::readDepthPng()");
  if (!mat) return mat.error();
  if (mat->type() != CV_16UC1)
    return core::fail("io::readDepthPng(): {}: expected a 16-bit single-channel image, got {}-bit with {} "
                      "channel(s)",
                      path.string(), mat->depth() == CV_8U ? 8 : mat->depth() == CV_16U ? 16 : 32,
                      mat->channels());
  cv::Mat m = mat->isContinuous() ? *mat : mat->clone();
  core::DepthImage16 depth;
  depth.unitsPerMetre = unitsPerMetre;
  depth.raw = core::ImageU16(m.cols, m.rows, 1);
  std::memcpy(depth.raw.data.data(), m.data, depth.raw.data.size() * sizeof(std::uint16_t));
  return depth;
}

core::Status writeDepthPng(const core::DepthImage16& depth, const std::filesystem::path& path) {
  const auto& raw = depth.raw;
  if (raw.width <= 0 || raw.height <= 0 || raw.channels != 1 ||
      raw.data.size() != static_cast<std::size_t>(raw.width) * raw.height)
    return core::fail("io::writeDepthPng(): {}: depth image must be non-empty with one channel",
                      path.string());
  const cv::Mat view(raw.height, raw.width, CV_16UC1, const_cast<std::uint16_t*>(raw.data.data()));
  auto bytes = encodeMatPng(view, "io::writeDepthPng()", path.string());
  if (!bytes) return bytes.error();
  return detail::writeFileAtomic(path, bytes->data(), bytes->size(), "io::writeDepthPng()");
}

}  // namespace bsvr::io
