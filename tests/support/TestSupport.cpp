#include "TestSupport.h"

#include <cstdlib>

namespace bsvr::test {

std::filesystem::path externalDataDir() {
  if (const char* env = std::getenv("BSVR_EXTERNAL_DATA")) return env;  // override without reconfiguring
  return BSVR_EXTERNAL_DATA_DIR;
}
std::filesystem::path sourceDir() { return BSVR_SOURCE_DIR; }
std::filesystem::path binaryDir() { return BSVR_BINARY_DIR; }

std::filesystem::path scratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "no-test";
  for (char& c : name)
    if (c == '/') c = '_';
  const std::filesystem::path dir = binaryDir() / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

bool updateGolden() {
  const char* env = std::getenv("BSVR_UPDATE_GOLDEN");
  return env && std::string(env) == "1";
}

}  // namespace bsvr::test
