#pragma once
// JSON helpers (nlohmann-json): Eigen conversions, checked field access with messages that
// name the file and the key, atomic writing.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "fvg/core/rigid3.h"

namespace fvg {

using Json = nlohmann::json;

Json ToJson(const Eigen::Vector3d& v);
Json ToJson(const Eigen::Vector2d& v);
Json ToJson(const Rigid3d& pose);  // {"rotation_wxyz": [...], "translation": [...]}

// Reads and parses a JSON file; throws fvg::Error "<file>: <what>" on failure.
Json ReadJsonFile(const std::filesystem::path& path);
// Writes pretty-printed JSON atomically.
void WriteJsonFile(const std::filesystem::path& path, const Json& json);

// Checked accessors: `where` names the file/object for messages ("dataset.json: views[3]").
const Json& RequireKey(const Json& object, const std::string& key, const std::string& where);
double RequireNumber(const Json& object, const std::string& key, const std::string& where);
Eigen::Vector3d RequireVector3(const Json& object, const std::string& key, const std::string& where);
// Parses {"rotation_wxyz": [w,x,y,z], "translation": [x,y,z]}; rejects NaN and non-unit quaternions.
Rigid3d RequirePose(const Json& object, const std::string& key, const std::string& where);

}  // namespace fvg
