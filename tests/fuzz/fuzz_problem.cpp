// libFuzzer target: the problem-file loader (graph::parseProblem), which also builds the graph.
#include "fuzz_common.hpp"
#include "tubewalk/graph/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tubewalk::fuzz::runOne(data, size, [](const std::string& t) { (void)tubewalk::graph::parseProblem(t, "fuzz.yaml"); });
}
