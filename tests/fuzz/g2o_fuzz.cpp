// g2o pose graphs (shared/io/pose_graph_io.h ParseG2o): any text gives a graph
// or an error; a parsed graph formats and parses back with as many nodes and edges.
#include "shared/io/pose_graph_io.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const Result<mapping::PoseGraph> graph = io::ParseG2o(fuzz::AsText(data, size), "fuzz.g2o");
  if (!graph.ok()) return 0;
  const Result<std::string> text = io::FormatG2o(*graph);
  if (!text.ok()) return 0;
  const Result<mapping::PoseGraph> again = io::ParseG2o(*text, "again.g2o");
  FUZZ_CHECK(again.ok());
  FUZZ_CHECK(again->num_nodes() == graph->num_nodes());
  FUZZ_CHECK(again->edges().size() == graph->edges().size());
  return 0;
}
