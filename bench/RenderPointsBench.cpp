// bench_render_points: frames per second for N random coloured points (1 M, 5 M; point size 2) at
// 1280x720 — bsvr's renderer on OSMesa/llvmpipe (with and without Morton-sorting the cloud on upload)
// against VTK 9.1 rendering the same cloud offscreen (with its default 4x multisampling on llvmpipe,
// and with SetMultiSamples(0)). Every timed frame ends with glFinish plus a one-pixel readback, so
// the time covers the rasterisation and not just command submission. Run through bench/run.sh.
#include <benchmark/benchmark.h>

#include <bsvr/render/Renderer.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#ifdef BSVR_BENCH_WITH_VTK
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#endif

namespace {

constexpr int kWidth = 1280;
constexpr int kHeight = 720;
const glm::vec3 kLo(-5.0f, -5.0f, 0.0f), kHi(5.0f, 5.0f, 3.0f);

bsvr::render::Camera benchCamera() {
  bsvr::render::Camera cam;
  cam.eye = {9.0f, -11.0f, 7.0f};
  cam.target = {0.0f, 0.0f, 1.5f};
  cam.fovYDegrees = 60.0f;
  cam.nearPlane = 0.5f;
  cam.farPlane = 50.0f;
  return cam;
}

// The same random cloud for every benchmark of a size (fixed seed).
const bsvr::core::PointCloud& cloudOf(std::size_t n) {
  static std::map<std::size_t, bsvr::core::PointCloud> clouds;
  auto it = clouds.find(n);
  if (it != clouds.end()) return it->second;
  bsvr::core::PointCloud& c = clouds[n];
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> ux(kLo.x, kHi.x), uy(kLo.y, kHi.y), uz(kLo.z, kHi.z);
  std::uniform_int_distribution<int> byte(0, 255);
  c.reserve(n, true, false);
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.push_back({ux(rng), uy(rng), uz(rng)});
    c.colors.push_back(glm::u8vec3(byte(rng), byte(rng), byte(rng)));
  }
  return c;
}

// Share of pixels that differ from the background, to check that a frame really shows the cloud.
template <class Get>
double coverage(int w, int h, Get get) {
  std::size_t n = 0;
  for (int y = 0; y < h; y += 4)
    for (int x = 0; x < w; x += 4) n += get(x, y);
  return double(n) / double((w / 4) * (h / 4));
}

void BM_BsvrPoints(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool morton = state.range(1) != 0;
  auto ctx = bsvr::render::OffscreenContext::create(kWidth, kHeight);
  if (!ctx) return state.SkipWithError(ctx.message().c_str());
  auto r = bsvr::render::Renderer::create(**ctx);
  if (!r) return state.SkipWithError(r.message().c_str());
  bsvr::render::Renderer& renderer = **r;
  bsvr::render::CloudUploadOptions opts;
  opts.mortonSort = morton;
  auto cloud = renderer.upload(cloudOf(n), opts);
  if (!cloud) return state.SkipWithError(cloud.message().c_str());
  bsvr::render::PointStyle style;
  style.sizePixels = 2.0f;
  const auto cam = benchCamera();
  auto frame = [&] {
    renderer.beginFrame(cam, {0, 0, 0, 1});
    renderer.draw(*cloud, glm::mat4(1.0f), style);
    renderer.endFrame();
    renderer.finish();
  };
  frame();
  const auto img = renderer.readPixels();
  const double cov = coverage(kWidth, kHeight, [&](int x, int y) {
    return img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2) > 0;
  });
  if (cov < 0.05) return state.SkipWithError("bsvr frame shows almost no points");
  for (auto _ : state) {
    frame();
    benchmark::DoNotOptimize(renderer.stats().points);
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["coverage"] = cov;
  state.counters["points"] = double(n);
}

#ifdef BSVR_BENCH_WITH_VTK
void BM_VtkPoints(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool noMultisampling = state.range(1) != 0;
  // Like for like: VTK can get the same Morton-ordered cloud that bsvr sorts itself on upload.
  const bool morton = state.range(2) != 0;
  if (!std::getenv("DISPLAY")) return state.SkipWithError("VTK (Debian, X only) needs a display: use bench/run.sh");
  const auto& src = cloudOf(n);

  vtkNew<vtkFloatArray> xyz;
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(n));
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(n));
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfTuples(2);
  offsets->SetValue(0, 0);
  offsets->SetValue(1, static_cast<vtkIdType>(n));
  connectivity->SetNumberOfTuples(static_cast<vtkIdType>(n));
  std::vector<std::uint32_t> order;
  if (morton) order = bsvr::core::mortonOrder(src.positions);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t s = morton ? order[i] : i;
    xyz->SetTypedTuple(static_cast<vtkIdType>(i), &src.positions[s].x);
    rgb->SetTypedTuple(static_cast<vtkIdType>(i), &src.colors[s].x);
    connectivity->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(i));
  }
  vtkNew<vtkPoints> points;
  points->SetData(xyz);
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, connectivity);  // one poly-vertex cell over every point
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(rgb);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(2.0f);
  actor->GetProperty()->SetLighting(false);
  vtkNew<vtkRenderer> ren;
  ren->AddActor(actor);
  ren->SetBackground(0, 0, 0);
  const auto cam = benchCamera();
  vtkCamera* vc = ren->GetActiveCamera();
  vc->SetPosition(cam.eye.x, cam.eye.y, cam.eye.z);
  vc->SetFocalPoint(cam.target.x, cam.target.y, cam.target.z);
  vc->SetViewUp(0, 0, 1);
  vc->SetViewAngle(cam.fovYDegrees);
  vc->SetClippingRange(cam.nearPlane, cam.farPlane);
  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  if (noMultisampling) win->SetMultiSamples(0);
  win->SetSize(kWidth, kHeight);
  win->AddRenderer(ren);
  auto frame = [&] {
    win->Render();
    win->WaitForCompletion();
    unsigned char* pixel = win->GetPixelData(0, 0, 0, 0, 0);
    delete[] pixel;
  };
  frame();
  unsigned char* all = win->GetPixelData(0, 0, kWidth - 1, kHeight - 1, 0);
  const double cov = coverage(kWidth, kHeight, [&](int x, int y) {
    const unsigned char* p = all + (std::size_t(y) * kWidth + x) * 3;
    return p[0] + p[1] + p[2] > 0;
  });
  delete[] all;
  if (cov < 0.05) return state.SkipWithError("VTK frame shows almost no points");
  for (auto _ : state) frame();
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["coverage"] = cov;
  state.counters["points"] = double(n);
  state.counters["multisamples"] = win->GetMultiSamples();
}
#endif

}  // namespace

// Args: {points, morton sort (bsvr) / no multisampling (VTK)}. Wall time: llvmpipe renders on its own
// threads, so the calling thread's CPU time would say nothing.
BENCHMARK(BM_BsvrPoints)
    ->ArgNames({"points", "morton"})
    ->Args({1000000, 0})->Args({1000000, 1})->Args({5000000, 0})->Args({5000000, 1})
    ->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);
#ifdef BSVR_BENCH_WITH_VTK
BENCHMARK(BM_VtkPoints)
    ->ArgNames({"points", "nomsaa", "morton"})
    ->Args({1000000, 0, 0})->Args({1000000, 1, 0})->Args({1000000, 1, 1})
    ->Args({5000000, 0, 0})->Args({5000000, 1, 0})->Args({5000000, 1, 1})
    ->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);
#endif

BENCHMARK_MAIN();
