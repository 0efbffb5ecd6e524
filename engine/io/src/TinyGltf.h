// engine/io (private): the one way this module includes tinygltf. The macros must be identical in
// every translation unit (they change inline members of tinygltf::TinyGLTF); stb is switched off
// because images are decoded and encoded through OpenCV (io/Image.h), which gives clear errors.
#pragma once
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
