// engine/sim (private): the Kinect-like error model applied to a rendered (exact) depth image and the
// colour noise; parameters and references are in SimOptions.h (DepthNoise).
#pragma once
#include <random>

#include "bsvr/core/Image.h"
#include "bsvr/sim/SimOptions.h"

namespace bsvr::sim {

// In place on metres (0 = no surface). Always: dropouts at depth discontinuities (on the exact depth)
// and outside [minDepth, maxDepth]. With `random`: Gaussian axial noise, disparity (or fixed-step)
// quantisation and random dropouts.
void applyKinectDepthModel(core::ImageF& depth, const DepthNoise& model, bool random, std::mt19937_64& rng);
void addColourNoise(core::ImageU8& rgb, double sigma, std::mt19937_64& rng);

}  // namespace bsvr::sim
