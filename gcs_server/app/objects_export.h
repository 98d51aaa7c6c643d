// objects.json and the objects' crops (issue 16 §4, docs/api.md "objects.json"):
// the mission's fused objects (GroundStation::Objects, station_objects.h) as
// the download, its crops as objects/<id>.png in bundle.zip and on their own
// (/api/v1/missions/{id}/objects/<id>.png), and the dashboard's poll
// (/api/v1/missions/{id}/objects?since=<version>).
#ifndef CARTOMATIC_GCS_SERVER_APP_OBJECTS_EXPORT_H_
#define CARTOMATIC_GCS_SERVER_APP_OBJECTS_EXPORT_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "gcs_server/app/mission_exports.h"
#include "gcs_server/station/station_objects.h"
#include "shared/core/status.h"
#include "shared/io/zip_archive.h"

namespace cartomatic::gcs {

// The document: {"frame", "version", "objects": [...], "stats": {...}}.
std::string ObjectsJson(const ObjectsSnapshot& snapshot);

// objects.json. kNotFound without detections.
Result<std::string> ExportObjectsJson(MissionSource& source);
// Every object's crop as <folder>objects/<id>.png (none without detections).
Status AddObjectCrops(MissionSource& source, const std::string& folder, io::ZipWriter* zip);
// "objects/<id>.png": that object's crop. kNotFound for an unknown id or an
// object without a crop; kInvalidArgument for a malformed name.
Result<std::string> ExportObjectCrop(MissionSource& source, std::string_view name);

// The dashboard's poll: {"version": v, "unchanged": true} when the objects
// are still at `since`, else objects.json.
Result<std::string> ObjectsPoll(const GroundStation& station, int64_t mission,
                                std::optional<uint64_t> since);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_OBJECTS_EXPORT_H_
