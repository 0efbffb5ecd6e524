// bench_mapper_peers (issue 4): bsvr's mapper side by side with two peer RGB-D trackers on the same
// frames of one recording, in one process, run one after the other (never concurrently: Open3D's
// OpenMP threads slow down sharply when the other core is busy, see ../shared/PEERS.md).
//
//   bsvr      mapping::buildMap into a temporary folder: its report's per-stage timings, and the ATE
//             of its trajectory.txt (robot mode when the recording has odometry.txt, else hand-held;
//             on a recording with odometry it is also run hand-held, i.e. without odometry, which is
//             what the peers get).
//   Open3D    frame-to-frame pipelines::odometry::ComputeRGBDOdometry, hybrid Jacobian, default
//             OdometryOption, identity initial guess, chained into a trajectory; every frame
//             integrated into a ScalableTSDFVolume (1 cm voxels, 4 cm truncation, RGB8).
//   OpenCV    frame-to-frame cv::rgbd::RgbdICPOdometry (contrib, default parameters) on
//             OdometryFrames, chained the same way.
//   static    a camera that never moves (the first frame's pose for all): the floor any tracker must
//             beat by a wide margin.
//
// Every system reads its frames through mapping::openRecording/loadFrame (same frames, same
// intrinsics); the peers' trajectories start at the first frame's ground-truth pose, and all ATEs
// come from mapping::evaluateAte against groundtruth.txt with its defaults (the mapper's own). The
// peers ignore lens distortion (as their TUM users do) and get no odometry. Timings exclude decoding
// and the conversion into the peer's image types.
//
// Usage: bench_mapper_peers REC [--max-frames N] [--repeat N] [--only bsvr,open3d,opencv,static]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/eval/TrajectoryEval.h"
#include "bsvr/mapping/mapper/MapBuilder.h"
#include "bsvr/mapping/rgbd/Recording.h"

#if BSVR_BENCH_WITH_OPEN3D
#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/pipelines/odometry/Odometry.h>
#include <open3d/pipelines/odometry/RGBDOdometryJacobian.h>
#include <open3d/utility/Logging.h>
#endif
#if BSVR_BENCH_WITH_OPENCV_RGBD
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>
#endif

namespace {

using namespace bsvr;
using Clock = std::chrono::steady_clock;

[[maybe_unused]] double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Row {
  std::string system;
  std::string note;
  int run = 1;
  std::size_t frames = 0;       // frames the system processed
  std::size_t tracked = 0;      // frames with a pose (bsvr: used; peers: frames minus failures)
  std::size_t failures = 0;     // peer reported failure (pose kept from the previous frame)
  std::optional<double> ateAligned, ateUnaligned;
  std::size_t atePairs = 0;
  std::optional<double> trackMs, integrateMs;  // per frame (tracking: per frame pair for the peers)
  std::string extra;
  std::string error;
};

struct Ate {
  std::optional<double> aligned, unaligned;
  std::size_t pairs = 0;
  std::string error;
};

Ate ateOf(const std::vector<io::TumPose>& estimated, const std::vector<io::TumPose>& groundTruth) {
  Ate a;
  if (groundTruth.empty()) {
    a.error = "no groundtruth.txt";
    return a;
  }
  auto r = mapping::evaluateAte(estimated, groundTruth);
  if (!r) {
    a.error = r.message();
    return a;
  }
  a.aligned = r->translation.rmse;
  if (r->hasUnaligned) a.unaligned = r->unaligned.rmse;
  a.pairs = r->pairs;
  return a;
}

void setAte(Row& row, const Ate& a) {
  row.ateAligned = a.aligned;
  row.ateUnaligned = a.unaligned;
  row.atePairs = a.pairs;
  if (!a.error.empty() && row.error.empty()) row.error = "ATE: " + a.error;
}

struct Bench {
  std::filesystem::path dir;
  mapping::RgbdRecording rec;
  std::vector<io::TumPose> groundTruth;
  std::size_t count = 0;  // frames used (after --max-frames)
  core::Pose anchor;      // first frame's ground truth (identity without one)
};

// ---- bsvr --------------------------------------------------------------------------------------

Row runBsvr(const Bench& b, std::size_t maxFrames, std::optional<mapping::SuperimposeMode> mode, int run) {
  Row row;
  row.run = run;
  char tmpl[] = "/tmp/bsvr_mapper_peers_XXXXXX";
  const char* tmp = mkdtemp(tmpl);
  if (!tmp) {
    row.system = "bsvr";
    row.error = "mkdtemp failed";
    return row;
  }
  const std::filesystem::path out = std::filesystem::path(tmp) / "map";
  mapping::MapOptions options;
  options.mode = mode;
  options.maxFrames = maxFrames;
  options.checkpointEvery = 0;  // no checkpoint I/O inside the timings
  core::SilentProgress progress;
  auto report = mapping::buildMap(b.dir, out, options, progress);
  if (!report) {
    row.system = "bsvr";
    row.error = report.message();
    std::filesystem::remove_all(tmp);
    return row;
  }
  row.system = "bsvr " + report->mode;
  row.note = report->mode == "robot" ? "odometry prior, 3-DOF + floor" : "no odometry, 6-DOF";
  row.frames = report->frames;
  row.tracked = report->used;
  const double n = std::max<std::size_t>(report->frames, 1);
  const mapping::StageTimes& t = report->times;
  row.trackMs = 1000.0 * (t.prepare + t.floor + t.features + t.superimpose) / n;
  row.integrateMs = 1000.0 * t.fuse / n;
  std::ostringstream extra;
  extra.setf(std::ios::fixed);
  extra.precision(1);
  extra << "ms/frame: load " << 1000.0 * t.load / n << ", prepare " << 1000.0 * t.prepare / n << ", floor "
        << 1000.0 * t.floor / n << ", features " << 1000.0 * t.features / n << ", superimpose "
        << 1000.0 * t.superimpose / n << ", fuse " << 1000.0 * t.fuse / n << "; wall " << 1000.0 * report->wallSeconds / n
        << "; " << report->points << " points";
  std::size_t skipped = 0;
  for (const auto& [reason, c] : report->skipped) {
    extra << "; skipped " << reason << " " << c;
    skipped += c;
  }
  row.extra = extra.str();
  // Same evaluation as the peers' (and as the report's own ateRmse).
  auto traj = io::readTumTrajectory(out / "trajectory.txt");
  if (traj) {
    // Hand-held mode writes the first camera's frame: move it onto the first ground-truth pose, as
    // the peers are, so that the unaligned error means the same for every row.
    if (report->mode == "handheld" && !traj->empty() && b.rec.frames.front().groundTruthCamera &&
        std::abs(traj->front().timestamp - b.rec.frames.front().timestamp) < 1e-6) {
      const core::Pose toGt = b.anchor * traj->front().pose.inverse();
      for (io::TumPose& p : *traj) p.pose = toGt * p.pose;
    }
    setAte(row, ateOf(*traj, b.groundTruth));
  } else {
    row.error = traj.message();
  }
  std::filesystem::remove_all(tmp);
  return row;
}

// ---- static camera -----------------------------------------------------------------------------

Row runStatic(const Bench& b) {
  Row row;
  row.system = "static camera";
  row.note = "never moves (reference)";
  row.frames = b.count;
  std::vector<io::TumPose> est;
  for (std::size_t i = 0; i < b.count; ++i) est.push_back({b.rec.frames[i].timestamp, b.anchor});
  row.tracked = est.size();
  setAte(row, ateOf(est, b.groundTruth));
  return row;
}

#if BSVR_BENCH_WITH_OPEN3D || BSVR_BENCH_WITH_OPENCV_RGBD
// core::Pose <-> row-major 4x4 (glm is column-major: m[col][row]).
template <class M>
void poseToRowMajor(const core::Pose& p, M& out) {
  const glm::dmat4 m = p.toMatrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[c][r];
}
template <class M>
core::Pose poseFromRowMajor(const M& in) {
  glm::dmat4 m(1.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = in(r, c);
  return core::Pose::fromMatrix(m);
}
#endif

// ---- Open3D ------------------------------------------------------------------------------------

#if BSVR_BENCH_WITH_OPEN3D
namespace o3d = open3d;

struct Open3dFrame {
  o3d::geometry::RGBDImage forOdometry;    // float intensity + float depth
  o3d::geometry::RGBDImage forIntegration;  // RGB8 + float depth
};

Open3dFrame toOpen3d(const mapping::LoadedFrame& f) {
  o3d::geometry::Image color, depth;
  color.Prepare(f.rgb.width, f.rgb.height, 3, 1);
  std::copy(f.rgb.data.begin(), f.rgb.data.end(), color.data_.begin());
  depth.Prepare(f.depth.width, f.depth.height, 1, 4);
  std::memcpy(depth.data_.data(), f.depth.data.data(), f.depth.data.size() * sizeof(float));
  Open3dFrame out;
  // Depth is already metres: scale 1, Open3D's default truncation (3 m) for the TSDF, and the
  // odometry's own depth_max (4 m) for tracking.
  out.forOdometry = *o3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, 1000.0, true);
  out.forIntegration = *o3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, 3.0, false);
  return out;
}

Row runOpen3d(const Bench& b, int run) {
  Row row;
  row.system = "Open3D 0.16 hybrid";
  row.note = "no odometry, f2f, TSDF 1 cm";
  row.run = run;
  const core::CameraIntrinsics& k = b.rec.intrinsics;
  const o3d::camera::PinholeCameraIntrinsic intr(k.width, k.height, k.fx, k.fy, k.cx, k.cy);
  o3d::pipelines::integration::ScalableTSDFVolume volume(0.01, 0.04,
                                                         o3d::pipelines::integration::TSDFVolumeColorType::RGB8);
  const o3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm jacobian;
  const o3d::pipelines::odometry::OdometryOption option;
  std::vector<io::TumPose> est;
  std::optional<Open3dFrame> previous;
  core::Pose pose = b.anchor;
  double odoMs = 0, intMs = 0;
  std::size_t odoCalls = 0, loadFailures = 0;
  for (std::size_t i = 0; i < b.count; ++i) {
    auto loaded = mapping::loadFrame(b.rec, b.rec.frames[i]);
    if (!loaded) {
      ++loadFailures;
      continue;
    }
    Open3dFrame frame = toOpen3d(*loaded);
    if (previous) {
      // source = this frame, target = the previous one: T maps this frame's points into the previous
      // camera, so camera_i = camera_{i-1} * T.
      const auto t0 = Clock::now();
      auto [ok, T, info] = o3d::pipelines::odometry::ComputeRGBDOdometry(
          frame.forOdometry, previous->forOdometry, intr, Eigen::Matrix4d::Identity(), jacobian, option);
      odoMs += msSince(t0);
      ++odoCalls;
      (void)info;
      if (ok)
        pose = pose * poseFromRowMajor(T);
      else
        ++row.failures;
    }
    Eigen::Matrix4d extrinsic;  // world -> camera
    poseToRowMajor(pose.inverse(), extrinsic);
    const auto t1 = Clock::now();
    volume.Integrate(frame.forIntegration, intr, extrinsic);
    intMs += msSince(t1);
    est.push_back({b.rec.frames[i].timestamp, pose});
    previous = std::move(frame);
  }
  row.frames = est.size();
  row.tracked = est.size() - row.failures;
  if (odoCalls) row.trackMs = odoMs / odoCalls;
  if (!est.empty()) row.integrateMs = intMs / est.size();
  setAte(row, ateOf(est, b.groundTruth));
  const auto t2 = Clock::now();
  auto cloud = volume.ExtractPointCloud();
  row.extra = std::to_string(cloud->points_.size()) + " TSDF points (extracted in " +
              std::to_string(static_cast<int>(msSince(t2))) + " ms, untimed)";
  if (loadFailures) row.extra += "; " + std::to_string(loadFailures) + " frames unreadable";
  return row;
}
#endif

// ---- OpenCV rgbd -------------------------------------------------------------------------------

#if BSVR_BENCH_WITH_OPENCV_RGBD
cv::Ptr<cv::rgbd::OdometryFrame> toOpenCv(const mapping::LoadedFrame& f) {
  cv::Mat grey(f.rgb.height, f.rgb.width, CV_8UC1);
  for (int y = 0; y < f.rgb.height; ++y)
    for (int x = 0; x < f.rgb.width; ++x) {
      const std::uint8_t* p = &f.rgb.data[f.rgb.index(x, y)];
      grey.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8);
    }
  cv::Mat depth(f.depth.height, f.depth.width, CV_32FC1);
  for (int y = 0; y < f.depth.height; ++y)
    for (int x = 0; x < f.depth.width; ++x) {
      const float d = f.depth.at(x, y);
      depth.at<float>(y, x) = d > 0.0f ? d : std::numeric_limits<float>::quiet_NaN();  // rgbd's "no depth"
    }
  return cv::rgbd::OdometryFrame::create(grey, depth);
}

Row runOpenCv(const Bench& b, int run) {
  Row row;
  row.system = "OpenCV RgbdICPOdometry";
  row.note = "no odometry, f2f, no fusion";
  row.run = run;
  const core::CameraIntrinsics& k = b.rec.intrinsics;
  cv::Mat camera = (cv::Mat_<float>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Ptr<cv::rgbd::RgbdICPOdometry> odometry = cv::rgbd::RgbdICPOdometry::create(camera);
  std::vector<io::TumPose> est;
  cv::Ptr<cv::rgbd::OdometryFrame> previous;
  core::Pose pose = b.anchor;
  double odoMs = 0;
  std::size_t odoCalls = 0, loadFailures = 0;
  std::string exception;
  for (std::size_t i = 0; i < b.count; ++i) {
    auto loaded = mapping::loadFrame(b.rec, b.rec.frames[i]);
    if (!loaded) {
      ++loadFailures;
      continue;
    }
    cv::Ptr<cv::rgbd::OdometryFrame> frame = toOpenCv(*loaded);
    if (previous) {
      // src = this frame, dst = the previous one: dst_p = Rt * src_p, so camera_i = camera_{i-1} * Rt.
      // The frames' pyramids are cached in the OdometryFrame, so each is built once (CACHE_ALL).
      cv::Mat Rt;
      bool ok = false;
      const auto t0 = Clock::now();
      try {
        ok = odometry->compute(frame, previous, Rt);
      } catch (const cv::Exception& e) {
        exception = e.what();
      }
      odoMs += msSince(t0);
      ++odoCalls;
      if (ok)
        pose = pose * poseFromRowMajor(cv::Mat_<double>(Rt));
      else
        ++row.failures;
    } else {
      const auto t0 = Clock::now();
      odometry->prepareFrameCache(frame, cv::rgbd::OdometryFrame::CACHE_ALL);
      odoMs += msSince(t0);
    }
    est.push_back({b.rec.frames[i].timestamp, pose});
    previous = frame;
  }
  row.frames = est.size();
  row.tracked = est.size() - row.failures;
  if (odoCalls) row.trackMs = odoMs / odoCalls;
  setAte(row, ateOf(est, b.groundTruth));
  if (!exception.empty()) row.extra = "exception: " + exception;
  if (loadFailures) row.extra += "; " + std::to_string(loadFailures) + " frames unreadable";
  return row;
}
#endif

std::string fmt(const std::optional<double>& v, int precision) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, *v);
  return buf;
}

void printTable(const Bench& b, const std::vector<Row>& rows) {
  std::printf("\n%s: %zu frames %dx%d, intrinsics from %s, %s\n", b.dir.string().c_str(), b.count,
              b.rec.intrinsics.width, b.rec.intrinsics.height, b.rec.intrinsicsSource.c_str(),
              b.rec.hasOdometry ? "with odometry.txt" : "no odometry");
  std::printf("| %-24s | %-3s | %-31s | %6s | %7s | %7s | %9s | %10s | %10s |\n", "system", "run", "notes",
              "frames", "tracked", "ATE (m)", "ATE unal.", "ms/fr trk", "ms/fr int");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(26, '-').c_str(), std::string(5, '-').c_str(),
              std::string(33, '-').c_str(), std::string(8, '-').c_str(), std::string(9, '-').c_str(),
              std::string(9, '-').c_str(), std::string(11, '-').c_str(), std::string(12, '-').c_str(),
              std::string(12, '-').c_str());
  for (const Row& r : rows) {
    std::printf("| %-24s | %3d | %-31s | %6zu | %7zu | %7s | %9s | %10s | %10s |\n", r.system.c_str(), r.run,
                r.note.c_str(), r.frames, r.tracked, fmt(r.ateAligned, 4).c_str(), fmt(r.ateUnaligned, 4).c_str(),
                fmt(r.trackMs, 1).c_str(), fmt(r.integrateMs, 1).c_str());
  }
  std::printf("\nATE: RMSE after rigid alignment (mapping::evaluateAte, groundtruth.txt, 0.02 s association);\n"
              "'ATE unal.': without alignment (peers and the static camera start at the first frame's ground truth;\n"
              "bsvr hand-held is moved there too; bsvr robot mode is in the map frame, as its ground truth).\n"
              "ms/frame tracking: bsvr prepare+floor+features+superimpose per frame; peers the odometry call per\n"
              "frame pair (pyramids, normals included). Integration: bsvr voxel fusion; Open3D ScalableTSDFVolume.\n"
              "Decoding and conversion into the peers' image types are not timed. Peers: no odometry, no distortion.\n");
  for (const Row& r : rows) {
    if (!r.extra.empty()) std::printf("  %s (run %d): %s\n", r.system.c_str(), r.run, r.extra.c_str());
    if (r.failures) std::printf("  %s (run %d): %zu odometry failures (pose kept)\n", r.system.c_str(), r.run, r.failures);
    if (!r.error.empty()) std::printf("  %s (run %d): ERROR %s\n", r.system.c_str(), r.run, r.error.c_str());
  }
  std::fflush(stdout);
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_mapper_peers REC [--max-frames N] [--repeat N] [--only bsvr,open3d,opencv,static]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  Bench b;
  b.dir = argv[1];
  std::size_t maxFrames = 0;
  int repeat = 1;
  std::set<std::string> only;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--max-frames" && i + 1 < argc) {
      maxFrames = std::strtoul(argv[++i], nullptr, 10);
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--only" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      for (std::string s; std::getline(ss, s, ',');) only.insert(s);
    } else {
      return usage();
    }
  }
  auto want = [&](const char* s) { return only.empty() || only.count(s) > 0; };

  auto rec = mapping::openRecording(b.dir);
  if (!rec) {
    std::fprintf(stderr, "bench_mapper_peers: %s\n", rec.message().c_str());
    return 1;
  }
  b.rec = std::move(*rec);
  b.count = maxFrames ? std::min(maxFrames, b.rec.frames.size()) : b.rec.frames.size();
  if (b.count == 0) {
    std::fprintf(stderr, "bench_mapper_peers: %s: no frames\n", b.dir.string().c_str());
    return 1;
  }
  if (b.rec.hasGroundTruth) {
    auto gt = io::readTumTrajectory(b.dir / "groundtruth.txt");
    if (gt) b.groundTruth = std::move(*gt);
    else std::fprintf(stderr, "bench_mapper_peers: %s\n", gt.message().c_str());
  }
  if (b.rec.frames.front().groundTruthCamera) b.anchor = *b.rec.frames.front().groundTruthCamera;

#if BSVR_BENCH_WITH_OPEN3D
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
#endif

  std::vector<Row> rows;
  if (want("static")) rows.push_back(runStatic(b));
  for (int run = 1; run <= repeat; ++run) {
    if (want("bsvr")) {
      rows.push_back(runBsvr(b, b.count, std::nullopt, run));
      if (b.rec.hasOdometry) rows.push_back(runBsvr(b, b.count, mapping::SuperimposeMode::Handheld, run));
    }
#if BSVR_BENCH_WITH_OPEN3D
    if (want("open3d")) rows.push_back(runOpen3d(b, run));
#else
    if (want("open3d") && run == 1) std::fprintf(stderr, "bench_mapper_peers: built without Open3D\n");
#endif
#if BSVR_BENCH_WITH_OPENCV_RGBD
    if (want("opencv")) rows.push_back(runOpenCv(b, run));
#else
    if (want("opencv") && run == 1) std::fprintf(stderr, "bench_mapper_peers: built without OpenCV rgbd\n");
#endif
    std::fprintf(stderr, "bench_mapper_peers: run %d of %d done\n", run, repeat);
  }
  printTable(b, rows);
  for (const Row& r : rows)
    if (!r.error.empty()) return 1;
  return 0;
}
