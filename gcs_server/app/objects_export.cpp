#include "gcs_server/app/objects_export.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <system_error>

#include "shared/io/rgb_png.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

double Round(double v, double step) { return std::round(v / step) * step; }

std::string CropPath(int id) { return "objects/" + std::to_string(id) + ".png"; }

const StationObject* FindObject(const ObjectsSnapshot& snapshot, std::string_view name) {
  constexpr std::string_view kPrefix = "objects/";
  constexpr std::string_view kSuffix = ".png";
  if (!name.starts_with(kPrefix) || !name.ends_with(kSuffix)) return nullptr;
  const std::string_view digits =
      name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  int id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || end != digits.data() + digits.size()) return nullptr;
  for (const StationObject& o : snapshot.objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

}  // namespace

std::string ObjectsJson(const ObjectsSnapshot& snapshot) {
  json objects = json::array();
  for (const StationObject& so : snapshot.objects) {
    const FusedObject& o = so.object;
    json probabilities = json::object();
    for (int k = 0; k < kNumObjectClasses; ++k) {
      probabilities[std::string(kObjectClassNames[static_cast<size_t>(k)])] =
          Round(o.class_probabilities[static_cast<size_t>(k)], 1e-4);
    }
    objects.push_back({
        {"id", so.id},
        {"class", std::string(kObjectClassNames[static_cast<size_t>(o.best_class)])},
        {"confidence", Round(o.confidence, 1e-4)},
        {"class_probabilities", probabilities},
        {"position", {Round(o.position.x(), 1e-3), Round(o.position.y(), 1e-3)}},
        {"position_sigma_m", Round(o.sigma, 1e-4)},
        {"footprint",
         {{"centre", {Round(o.position.x(), 1e-3), Round(o.position.y(), 1e-3)}},
          {"half", {Round(o.half.x(), 1e-3), Round(o.half.y(), 1e-3)}},
          {"yaw", Round(o.yaw, 1e-4)}}},
        {"height_m", Round(o.height, 1e-3)},
        {"views", o.views},
        {"robots", json(std::vector<int>(o.robots.begin(), o.robots.end()))},
        {"first_seen", Round(ToSeconds(o.first_seen), 1e-3)},
        {"last_seen", Round(ToSeconds(o.last_seen), 1e-3)},
        {"crop", o.crop ? json(CropPath(so.id)) : json(nullptr)},
        {"confirmed", o.confirmed},
        {"baseline_m", Round(o.baseline, 1e-3)},
    });
  }
  const StationObjectsStats& s = snapshot.stats;
  const json stats = {
      {"detections", s.detections},
      {"views_fused", s.fusion.views},
      {"views_ignored", s.fusion.ignored},
      {"duplicates", s.duplicates},
      {"refused", s.refused},
      {"crops", s.crops},
      {"refusions", s.refusions},
      {"last_fusion_ms", Round(s.last_fusion_ms, 1e-3)},
      {"views_per_second", Round(s.views_per_second, 1.0)},
  };
  return json{
      {"frame", "mission"}, {"version", snapshot.version}, {"objects", objects}, {"stats", stats}}
      .dump();
}

Result<std::string> ExportObjectsJson(MissionSource& source) {
  const Result<ObjectsSnapshot>& snapshot = source.objects();
  if (!snapshot.ok()) return snapshot.status();
  return ObjectsJson(*snapshot);
}

Status AddObjectCrops(MissionSource& source, const std::string& folder, io::ZipWriter* zip) {
  const Result<ObjectsSnapshot>& snapshot = source.objects();
  if (!snapshot.ok()) return Status::Ok();  // No objects: no crops (objects.json is left out too).
  for (const StationObject& so : snapshot->objects) {
    if (!so.object.crop) continue;
    Result<std::string> png = io::EncodeRgbPng(*so.object.crop);
    if (!png.ok()) return png.status().WithContext("object " + std::to_string(so.id));
    CARTO_RETURN_IF_ERROR(zip->Add(folder + CropPath(so.id), *png));
  }
  return Status::Ok();
}

Result<std::string> ExportObjectCrop(MissionSource& source, std::string_view name) {
  const Result<ObjectsSnapshot>& snapshot = source.objects();
  if (!snapshot.ok()) return snapshot.status();
  const StationObject* o = FindObject(*snapshot, name);
  if (o == nullptr) {
    return NotFoundError("no object for '" + std::string(name.substr(0, 64)) +
                         "' (objects/<id>.png with an id of objects.json)");
  }
  if (!o->object.crop) {
    return NotFoundError("object " + std::to_string(o->id) + " has no crop (no view sent one)");
  }
  return io::EncodeRgbPng(*o->object.crop);
}

Result<std::string> ObjectsPoll(const GroundStation& station, int64_t mission,
                                std::optional<uint64_t> since) {
  Result<ObjectsSnapshot> snapshot = station.Objects(mission);
  if (!snapshot.ok()) return snapshot.status();
  if (since && *since == snapshot->version) {
    return json{{"version", snapshot->version}, {"unchanged", true}}.dump();
  }
  return ObjectsJson(*snapshot);
}

}  // namespace cartomatic::gcs
