// mapping/markers: ArUco detection (paper V.A). A 360-degree equirectangular panorama is reprojected
// into overlapping ~90-degree perspective views (enough yaw/pitch steps that every marker lies wholly
// inside one, across the left/right seam and at the poles), OpenCV's aruco detector runs on each
// (corner refinement on), and for every id the view where the marker is most central is kept. Its
// corners go back to ray directions of the panorama camera and its pose is estimated from the four
// corners and the marker size (solvePnP IPPE_SQUARE): Code_pos3D / Code_rot3D. The same detection also
// runs directly on distorted pinhole images (the RGB-D colour frames, full k1..k6, p1, p2 model).
//
// Frames. Panorama camera: x forward, y left, z up (core/Equirectangular.h). Pinhole camera: OpenCV's
// optical frame. Marker frame: OpenCV's — origin at the centre of the black square, x to the right
// of the printed image, y up the printed image, z out of the printed face; for a marker lying face
// up on the floor, z is up and x is the marker's "forward" (markers.json yaw_deg).
#pragma once
#include <array>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"

namespace bsvr::mapping {

struct MarkerDetectorOptions {
  std::string dictionary = "DICT_4X4_50";  // any cv::aruco predefined name, e.g. DICT_6X6_250, DICT_APRILTAG_36h11
  double markerSize = 0.2;                 // black square side, metres
  // Perspective views of the panorama: field of view and angular steps (the overlap, fov - step, must
  // exceed the largest angle a marker subtends for it to fit wholly in one view).
  double viewFovDeg = 90.0;
  double yawStepDeg = 45.0;
  double pitchStepDeg = 45.0;   // rows at 0, +-step, ... up to +-90 (poles get one view each)
  double resolutionScale = 1.25;  // view pixels per panorama pixel (angular), at the view centre
  bool cornerRefinement = true;   // CORNER_REFINE_SUBPIX
};

// One marker seen in one image.
struct MarkerObservation {
  int id = -1;
  // OpenCV corner order: the printed image's top-left, top-right, bottom-right, bottom-left.
  // Panorama: continuous equirect pixel (u, v); pinhole image: distorted pixel.
  std::array<glm::dvec2, 4> corners{};
  std::array<glm::dvec3, 4> cornerRays{};  // unit directions in the camera frame
  core::Pose cameraFromMarker;             // Code_pos3D / Code_rot3D
  double distance = 0.0;                   // metres, camera to marker centre
  double offAxisDeg = 0.0;                 // marker centre from the axis of the view it was kept from
  double sidePixels = 0.0;                 // mean side length in that view (detection quality)
  double reprojectionErrorPx = 0.0;        // RMS of the four corners in that view
};

// Detections in an equirectangular panorama (width = 2 * height, RGB, RGBA or grey), one per id.
// No markers -> empty vector (not an error). Fails on an empty or malformed image or an unknown
// dictionary (the message names it and lists the known ones).
core::Result<std::vector<MarkerObservation>> detectInPanorama(const core::ImageU8& equirect,
                                                             const MarkerDetectorOptions& options);

// Detections in a pinhole image with `intrinsics` (distortion included), one per id; corner rays and
// the pose are in the optical frame. Fails on an empty image, a size that disagrees with the
// intrinsics, or an unknown dictionary.
core::Result<std::vector<MarkerObservation>> detectInImage(const core::ImageU8& image, const core::CameraIntrinsics& intrinsics,
                                                          const MarkerDetectorOptions& options);

// The predefined dictionary names detectInPanorama/detectInImage accept.
const std::vector<std::string>& markerDictionaryNames();

// Paper V.B: marker in the map frame = Arc (robot base in the map) * Camera (camera mount in the base)
// * Code (marker in the camera frame). Written out so the tests can check it by hand.
core::Pose composeMarkerPose(const core::Pose& worldFromBase, const core::Pose& baseFromCamera,
                             const core::Pose& cameraFromMarker);

// "Snap to the floor": the four corner rays (camera frame) of `observation`, taken from
// `worldFromCamera`, intersected with the plane z = floorZ of the map frame, and the marker square
// fitted to the four points (centre = their mean, yaw from the marker's +x edge directions).
// Result: marker frame with z up (roll = pitch = 0) at z = floorZ. Fails when a ray does not hit the
// plane in front of the camera or the fitted side differs from `markerSize` by more than 25 %.
struct FloorFit {
  core::Pose worldFromMarker;
  double sideResidual = 0.0;  // metres: RMS of the four points from the fitted square's corners
};
core::Result<FloorFit> snapToFloor(const MarkerObservation& observation, const core::Pose& worldFromCamera, double floorZ,
                                   double markerSize);

}  // namespace bsvr::mapping
