// The tinygltf implementation, compiled once for this module (Debian's README allows either this or
// its shared library; compiling it here keeps the stb-free configuration of TinyGltf.h consistent).
#define TINYGLTF_IMPLEMENTATION
#include "TinyGltf.h"
