#include "tools/engine/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

namespace twinbench {

JsonIn::JsonIn(const nlohmann::json& value, std::string where, std::string path)
    : value_(&value), where_(std::move(where)), path_(std::move(path)) {}

void JsonIn::Fail(const std::string& problem) const {
  throw RecordError(where_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + problem);
}

std::string JsonIn::Describe() const {
  switch (value_->type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    default:
      return value_->is_number() ? "a number" : "something else";
  }
}

JsonIn JsonIn::At(const std::string& key) const {
  std::optional<JsonIn> v = Find(key);
  if (!v) JsonIn(*value_, where_, path_.empty() ? key : path_ + "." + key).Fail("missing key");
  return *v;
}

std::optional<JsonIn> JsonIn::Find(const std::string& key) const {
  if (!value_->is_object()) Fail("expected an object, got " + Describe());
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonIn(*it, where_, path_.empty() ? key : path_ + "." + key);
}

std::optional<JsonIn> JsonIn::FindNonNull(const std::string& key) const {
  std::optional<JsonIn> v = Find(key);
  if (v && v->IsNull()) return std::nullopt;
  return v;
}

void JsonIn::OnlyKeys(std::initializer_list<const char*> known) const {
  if (!value_->is_object()) Fail("expected an object, got " + Describe());
  for (const auto& item : value_->items()) {
    const std::string& key = item.key();
    if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) {
      JsonIn(item.value(), where_, path_.empty() ? key : path_ + "." + key).Fail("unknown key");
    }
  }
}

double JsonIn::Number() const {
  if (!value_->is_number()) Fail("expected a number, got " + Describe());
  return value_->get<double>();
}

double JsonIn::NumberOrInfinity() const {
  if (value_->is_null()) return std::numeric_limits<double>::infinity();
  return Number();
}

int JsonIn::Int() const {
  if (!value_->is_number_integer()) Fail("expected an integer, got " + Describe());
  const auto v = value_->get<long long>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    Fail("integer out of range");
  }
  return static_cast<int>(v);
}

bool JsonIn::Bool() const {
  if (!value_->is_boolean()) Fail("expected true or false, got " + Describe());
  return value_->get<bool>();
}

std::string JsonIn::String() const {
  if (!value_->is_string()) Fail("expected a string, got " + Describe());
  return value_->get<std::string>();
}

std::vector<JsonIn> JsonIn::Array(int size) const {
  if (!value_->is_array()) Fail("expected an array, got " + Describe());
  if (size >= 0 && value_->size() != static_cast<std::size_t>(size)) {
    Fail("expected " + std::to_string(size) + " elements, got " + std::to_string(value_->size()));
  }
  std::vector<JsonIn> out;
  for (std::size_t i = 0; i < value_->size(); ++i) {
    out.emplace_back((*value_)[i], where_, path_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::vector<std::pair<std::string, JsonIn>> JsonIn::Members() const {
  if (!value_->is_object()) Fail("expected an object, got " + Describe());
  std::vector<std::pair<std::string, JsonIn>> out;
  for (const auto& [key, value] : value_->items()) {
    out.emplace_back(key, JsonIn(value, where_, path_.empty() ? key : path_ + "." + key));
  }
  return out;
}

std::vector<int> JsonIn::Ints() const {
  std::vector<int> out;
  for (const JsonIn& e : Array()) out.push_back(e.Int());
  return out;
}

void CheckSchemaVersion(const JsonIn& record, int expected) {
  const std::optional<JsonIn> v = record.Find("schema_version");
  if (!v) {
    record.Fail("no schema_version: written by an older twinbench (expected schema " +
                std::to_string(expected) + "); make it again");
  }
  const int got = v->Int();
  if (got != expected) {
    v->Fail("schema " + std::to_string(got) + ", this twinbench reads schema " +
            std::to_string(expected) + "; make it again");
  }
}

nlohmann::json ParseJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RecordError(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw RecordError(path + ": not JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::exception& e) {  // a number too large for a double
    throw RecordError(path + ": not JSON we can read: " + e.what());
  }
}

}  // namespace twinbench
