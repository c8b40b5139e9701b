// libFuzzer target: the design-artifact reader (DESIGN.json).
#include "fuzz_common.hpp"
#include "tubewalk/core/design_artifact.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tubewalk::fuzz::runOne(data, size, [](const std::string& t) { (void)tubewalk::core::designFromJson(t, "fuzz.json"); });
}
