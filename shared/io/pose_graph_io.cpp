#include "shared/io/pose_graph_io.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <unordered_map>
#include <vector>

#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

bool AllFinite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

Result<std::string> FormatG2o(const mapping::PoseGraph& graph) {
  std::string out;
  out.reserve(graph.num_nodes() * 48 + graph.edges().size() * 120);
  for (int k = 0; k < graph.num_nodes(); ++k) {
    const Pose2& p = graph.poses()[k];
    if (!AllFinite({p.x(), p.y(), p.theta()})) {
      return InvalidArgumentError(
          StrCat({"pose graph node ", std::to_string(k), ": pose is not finite"}));
    }
    out += StrCat({"VERTEX_SE2 ", std::to_string(k), " ", FormatDouble(p.x()), " ",
                   FormatDouble(p.y()), " ", FormatDouble(p.theta()), "\n"});
  }
  for (size_t k = 0; k < graph.edges().size(); ++k) {
    const mapping::PoseGraphEdge& e = graph.edges()[k];
    const Eigen::Matrix3d& i = e.information;
    if (!AllFinite({e.measurement.x(), e.measurement.y(), e.measurement.theta()}) ||
        !i.allFinite()) {
      return InvalidArgumentError(
          StrCat({"pose graph edge ", std::to_string(k), ": a value is not finite"}));
    }
    out += StrCat({"EDGE_SE2 ", std::to_string(e.from), " ", std::to_string(e.to)});
    for (double v : {e.measurement.x(), e.measurement.y(), e.measurement.theta(), i(0, 0), i(0, 1),
                     i(0, 2), i(1, 1), i(1, 2), i(2, 2)}) {
      out += ' ';
      out += FormatDouble(v);
    }
    out += '\n';
  }
  for (int k = 0; k < graph.num_nodes(); ++k) {
    if (graph.fixed(k)) out += StrCat({"FIX ", std::to_string(k), "\n"});
  }
  return out;
}

Status WriteG2o(const std::string& path, const mapping::PoseGraph& graph) {
  Result<std::string> text = FormatG2o(graph);
  if (!text.ok()) return text.status().WithContext(path);
  return WriteFileAtomically(path, *text);
}

Result<mapping::PoseGraph> ParseG2o(std::string_view text, std::string_view source_name) {
  mapping::PoseGraph graph;
  std::unordered_map<int64_t, int> index_of;
  FieldLines lines(text);
  std::vector<double> values;
  while (lines.Next()) {
    const std::vector<std::string_view>& f = lines.fields();
    const std::string where = StrCat({source_name, ":", std::to_string(lines.line_number()), ": "});
    const std::string_view tag = f[0];
    size_t expected = 0;
    if (tag == "VERTEX_SE2") {
      expected = 5;
    } else if (tag == "EDGE_SE2") {
      expected = 12;
    } else if (tag == "FIX") {
      expected = 0;  // One or more ids.
    } else {
      return DataLossError(StrCat(
          {where, "unsupported g2o element '", tag, "' (VERTEX_SE2, EDGE_SE2 and FIX are read)"}));
    }
    if (expected != 0 && f.size() != expected) {
      return DataLossError(StrCat({where, tag, ": expected ", std::to_string(expected),
                                   " fields, got ", std::to_string(f.size())}));
    }
    if (tag == "FIX" && f.size() < 2) return DataLossError(StrCat({where, "FIX without an id"}));
    // Ids first (integers), then the numbers.
    const size_t ids = tag == "EDGE_SE2" ? 2 : (tag == "VERTEX_SE2" ? 1 : f.size() - 1);
    std::vector<int64_t> id(ids);
    for (size_t k = 0; k < ids; ++k) {
      const std::optional<int64_t> v = ParseInt(f[1 + k]);
      if (!v) return DataLossError(StrCat({where, "id '", f[1 + k], "' is not an integer"}));
      id[k] = *v;
    }
    values.clear();
    for (size_t k = 1 + ids; k < f.size(); ++k) {
      const std::optional<double> v = ParseDouble(f[k]);
      if (!v || !std::isfinite(*v)) {
        return DataLossError(StrCat(
            {where, "field ", std::to_string(k + 1), " '", f[k], "' is not a finite number"}));
      }
      values.push_back(*v);
    }
    auto node = [&](int64_t vertex) -> std::optional<int> {
      const auto it = index_of.find(vertex);
      if (it == index_of.end()) return std::nullopt;
      return it->second;
    };
    if (tag == "VERTEX_SE2") {
      if (node(id[0])) {
        return DataLossError(StrCat({where, "vertex ", std::to_string(id[0]), " defined twice"}));
      }
      index_of[id[0]] = graph.AddNode(Pose2(values[0], values[1], values[2]));
    } else if (tag == "FIX") {
      for (int64_t v : id) {
        const std::optional<int> n = node(v);
        if (!n) return DataLossError(StrCat({where, "FIX of unknown vertex ", std::to_string(v)}));
        graph.SetFixed(*n, true);
      }
    } else {
      const std::optional<int> from = node(id[0]), to = node(id[1]);
      if (!from || !to) {
        return DataLossError(
            StrCat({where, "edge of unknown vertex ", std::to_string(from ? id[1] : id[0])}));
      }
      mapping::PoseGraphEdge e;
      e.from = *from;
      e.to = *to;
      e.measurement = Pose2(values[0], values[1], values[2]);
      e.information << values[3], values[4], values[5], values[4], values[6], values[7], values[5],
          values[7], values[8];
      const bool closure = std::abs(e.to - e.from) != 1;
      e.kind = closure ? mapping::EdgeKind::kLoopClosure : mapping::EdgeKind::kOdometry;
      e.robust = closure;
      if (Status s = graph.AddEdge(e); !s.ok()) {
        return DataLossError(StrCat({where, s.message()}));
      }
    }
  }
  return graph;
}

Result<mapping::PoseGraph> ReadG2o(const std::string& path) {
  Result<std::string> text = ReadFileToString(path, kMaxDataFileBytes);
  if (!text.ok()) return text.status();
  return ParseG2o(*text, path);
}

}  // namespace cartomatic::io
