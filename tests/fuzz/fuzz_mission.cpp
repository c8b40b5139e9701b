// libFuzzer target: the mission-file loader; relative problem paths resolve against examples/missions.
#include "fuzz_common.hpp"
#include "tubewalk/planning/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tubewalk::fuzz::runOne(data, size, [](const std::string& t) {
    (void)tubewalk::planning::parseMission(t, "fuzz.yaml", TUBEWALK_SOURCE_DIR "/examples/missions");
  });
}
