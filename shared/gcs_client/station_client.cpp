#include "shared/gcs_client/station_client.h"

#include <cctype>
#include <nlohmann/json.hpp>

#include "shared/http/http_client.h"
#include "shared/io/file_util.h"

namespace cartomatic::gcs_client {
namespace {

using nlohmann::json;

std::string Target(uint32_t id, const std::string& rest = {}) {
  return "/api/v1/missions/" + std::to_string(id) + rest;
}

// The station's own message of an error reply ({"error": {"code", "message"}}),
// else the body as it is.
std::string ErrorMessage(const std::string& body) {
  const json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_object() && j.contains("error") && j["error"].is_object()) {
    return j["error"].value("code", "") + ": " + j["error"].value("message", "");
  }
  return body;
}

Status HttpError(int status, const std::string& what, const std::string& body) {
  const std::string message = what + ": HTTP " + std::to_string(status) + " " + ErrorMessage(body);
  switch (status) {
    case 400:
      return InvalidArgumentError(message);
    case 401:
    case 403:
    case 409:
      return FailedPreconditionError(message);
    case 404:
      return NotFoundError(message);
    case 503:
      return UnavailableError(message);
    default:
      return InternalError(message);
  }
}

std::optional<Time> OptionalTime(const json& j) {
  return j.is_number() ? std::optional<Time>(TimeFromSeconds(j.get<double>())) : std::nullopt;
}

Result<StationMission> ParseMission(const json& j, const std::string& what) {
  const auto bad = [&](const std::string& field) {
    return DataLossError(what + ": field '" + field + "' missing or of the wrong type");
  };
  if (!j.is_object()) return DataLossError(what + ": a mission must be a JSON object");
  StationMission m;
  if (!j.contains("id") || !j["id"].is_number_unsigned()) return bad("id");
  m.id = j["id"].get<uint32_t>();
  const std::string state = j.value("state", "");
  if (state == "running") {
    m.state = StationMission::State::kRunning;
  } else if (state == "finished") {
    m.state = StationMission::State::kFinished;
  } else if (state == "aborted") {
    m.state = StationMission::State::kAborted;
  } else {
    return bad("state");
  }
  if (!j.contains("robots") || !j["robots"].is_array()) return bad("robots");
  for (const json& r : j["robots"]) {
    if (!r.is_number_integer()) return bad("robots");
    m.robots.push_back(r.get<int>());
  }
  if (j.contains("time_limit_s") && j["time_limit_s"].is_number()) {
    m.time_limit = FromSeconds(j["time_limit_s"].get<double>());
  }
  if (j.contains("strategy") && j["strategy"].is_string()) m.strategy = j["strategy"];
  if (j.contains("started_t")) m.started = OptionalTime(j["started_t"]);
  if (j.contains("ended_t")) m.ended = OptionalTime(j["ended_t"]);
  if (j.contains("end_reason") && j["end_reason"].is_string()) {
    m.end = MissionEndFromName(j["end_reason"].get<std::string>());
  }
  if (j.contains("coverage") && j["coverage"].is_number()) m.coverage = j["coverage"];
  if (j.contains("adopted_t")) m.adopted = OptionalTime(j["adopted_t"]);
  if (j.contains("keyframes") && j["keyframes"].is_object()) {
    const json& k = j["keyframes"];
    try {
      for (const json& r : k.at("robots")) {
        m.keyframes.push_back({r.at("robot").get<int>(), r.at("recorded").get<uint32_t>(),
                               r.at("stored").get<uint64_t>(), r.at("missing").get<uint64_t>()});
      }
      m.keyframes_complete = k.at("complete").get<bool>();
      m.keyframes_in_map = k.at("in_map").get<int>();
      if (k.contains("refused")) m.keyframes_refused = k.at("refused").get<int>();
      if (k.contains("final_map")) m.final_map = k.at("final_map").get<bool>();
    } catch (const json::exception& e) {
      return DataLossError(what + ": bad keyframes: " + e.what());
    }
  }
  return m;
}

Result<json> ParseJson(const std::string& body, const std::string& what) {
  json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return DataLossError(what + ": the reply is not JSON");
  return j;
}

}  // namespace

Result<std::string> ReadStationToken(const std::string& data_dir) {
  Result<std::string> text = io::ReadFileToString(data_dir + "/token");
  if (!text.ok()) return NotFoundError(data_dir + "/token: " + text.status().message());
  std::string token = std::move(text).value();
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.empty()) return NotFoundError(data_dir + "/token is empty");
  return token;
}

std::string StationClient::Url() const {
  return "http://" + address_.host + ":" + std::to_string(address_.port) + "/";
}

Result<StationClient::Reply> StationClient::Call(
    const std::string& method, const std::string& target, int expected, const std::string& body,
    std::optional<std::chrono::milliseconds> timeout) const {
  http::HttpClientRequest request;
  request.method = method;
  request.target = target;
  request.body = body;
  if (!address_.token.empty()) {
    request.headers.push_back({"Authorization", "Bearer " + address_.token});
  }
  Result<http::HttpClientReply> reply =
      http::HttpFetch(address_.host, address_.port, request, timeout.value_or(address_.timeout));
  if (!reply.ok()) return reply.status();
  if (reply->status != expected)
    return HttpError(reply->status, method + " " + target, reply->body);
  return Reply{reply->status, std::move(reply->body)};
}

Result<StationMission> StationClient::MissionCall(const std::string& method,
                                                  const std::string& target, int expected,
                                                  const std::string& body) const {
  Result<Reply> reply = Call(method, target, expected, body);
  if (!reply.ok()) return reply.status();
  const std::string what = method + " " + target;
  Result<json> j = ParseJson(reply->body, what);
  if (!j.ok()) return j.status();
  return ParseMission(*j, what);
}

Status StationClient::Health() const { return Call("GET", "/api/v1/health", 200).status(); }

Result<StationMission> StationClient::StartMission(const MissionStart& start) const {
  json body = json::object();
  if (start.robots) body["robots"] = *start.robots;
  if (start.time_limit) body["time_limit_s"] = ToSeconds(*start.time_limit);
  if (start.strategy) body["strategy"] = *start.strategy;
  return MissionCall("POST", "/api/v1/missions", 201, body.dump());
}

Result<StationMission> StationClient::AbortMission(uint32_t id) const {
  // "{}": every POST carries a JSON body and Content-Type (docs/api.md).
  return MissionCall("POST", Target(id, "/abort"), 200, "{}");
}

Status StationClient::ReportPlacement(uint32_t id, bool placed, const std::string& message,
                                      const std::vector<Pose2>& starts) const {
  json body = {{"placed", placed}, {"message", message}, {"starts", json::array()}};
  for (const Pose2& p : starts) body["starts"].push_back({p.x(), p.y(), p.theta()});
  return Call("POST", "/api/v1/placement/" + std::to_string(id) + "/outcome", 200, body.dump())
      .status();
}

Result<StationMission> StationClient::GetMission(uint32_t id) const {
  return MissionCall("GET", Target(id), 200);
}

Result<std::vector<StationMission>> StationClient::Missions() const {
  const std::string what = "GET /api/v1/missions";
  Result<Reply> reply = Call("GET", "/api/v1/missions", 200);
  if (!reply.ok()) return reply.status();
  Result<json> j = ParseJson(reply->body, what);
  if (!j.ok()) return j.status();
  if (!j->is_object() || !j->contains("missions") || !(*j)["missions"].is_array()) {
    return DataLossError(what + ": field 'missions' missing or not an array");
  }
  std::vector<StationMission> out;
  for (const json& m : (*j)["missions"]) {
    Result<StationMission> mission = ParseMission(m, what);
    if (!mission.ok()) return mission.status();
    out.push_back(std::move(mission).value());
  }
  return out;
}

Result<std::optional<StationMission>> StationClient::RunningMission() const {
  Result<std::vector<StationMission>> missions = Missions();
  if (!missions.ok()) return missions.status();
  for (StationMission& m : *missions) {
    if (m.state == StationMission::State::kRunning) return std::optional(std::move(m));
  }
  return std::optional<StationMission>();
}

Result<std::string> StationClient::DownloadBundle(uint32_t id) const {
  Result<Reply> reply = Call("GET", Target(id, "/bundle.zip"), 200, {}, address_.bundle_timeout);
  if (!reply.ok()) return reply.status();
  return std::move(reply->body);
}

Result<std::string> StationClient::DownloadMcap(uint32_t id) const {
  Result<Reply> reply = Call("GET", Target(id, "/mission.mcap"), 200);
  if (!reply.ok()) return reply.status();
  return std::move(reply->body);
}

}  // namespace cartomatic::gcs_client
