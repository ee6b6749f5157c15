#pragma once
// Reading the bench's JSON records with every key and type checked: a value and where it
// is (file, line, key path), so that any problem says "<file>: line <n>: <key.path>:
// <problem>". The schema (tools/engine/schema.cpp) is written with it.

#include <Eigen/Core>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace twinbench {

/// A record that cannot be read: the message names the file, line, key and problem.
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class JsonIn {
 public:
  /// `where` names the file and, for a line of a JSONL file, the line: "a/poses.jsonl: line 3".
  JsonIn(const nlohmann::json& value, std::string where, std::string path = "");

  /// A required key of an object.
  JsonIn At(const std::string& key) const;
  /// An optional key: nullopt when absent.
  std::optional<JsonIn> Find(const std::string& key) const;
  /// An optional key that may also be null.
  std::optional<JsonIn> FindNonNull(const std::string& key) const;
  /// Throws unless every key of the object is one of `known`.
  void OnlyKeys(std::initializer_list<const char*> known) const;

  double Number() const;
  /// A number, or null for a non-finite value (nlohmann writes infinities and NaN as null).
  double NumberOrInfinity() const;
  int Int() const;
  bool Bool() const;
  std::string String() const;
  bool IsNull() const { return value_->is_null(); }
  /// The elements of an array (of `size` elements when size >= 0).
  std::vector<JsonIn> Array(int size = -1) const;
  /// The object's members in key order.
  std::vector<std::pair<std::string, JsonIn>> Members() const;
  /// An array of N numbers, each times `scale`.
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(double scale = 1.0) const {
    const std::vector<JsonIn> a = Array(N);
    Eigen::Matrix<double, N, 1> v;
    for (int k = 0; k < N; ++k) v[k] = a[k].Number() * scale;
    return v;
  }
  std::vector<int> Ints() const;

  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  std::string Describe() const;
  const nlohmann::json* value_;
  std::string where_, path_;
};

/// Checks a record's schema_version: `expected`, or a RecordError saying which version the
/// file holds and that it must be made again.
void CheckSchemaVersion(const JsonIn& record, int expected);

/// Parses a whole JSON file; a RecordError naming the file (and the byte) when it cannot.
nlohmann::json ParseJsonFile(const std::string& path);

}  // namespace twinbench
