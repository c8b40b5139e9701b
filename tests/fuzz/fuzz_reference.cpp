// libFuzzer target: the reference reader (REF.csv), with and without expected column names.
#include "fuzz_common.hpp"
#include "tubewalk/core/reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tubewalk::fuzz::runOne(data, size, [](const std::string& t) {
    if (!t.empty() && (t[0] & 1)) {
      (void)tubewalk::core::referenceFromCsv(t, "fuzz.csv", {"x", "z", "theta", "v_f", "v_u", "iz"}, {"T", "omega"});
    } else {
      (void)tubewalk::core::referenceFromCsv(t, "fuzz.csv", {}, {});
    }
  });
}
