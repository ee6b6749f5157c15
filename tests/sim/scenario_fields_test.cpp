// The scenario's field lists (each settings struct's VisitFields) against their
// documentation: every key a reader visits has its row in scenarios/README.md.
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "sim/scenario.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

// A visitor that only records the dotted paths of the keys it is shown.
class KeyCollector {
 public:
  explicit KeyCollector(std::string prefix, std::vector<std::string>* keys)
      : prefix_(std::move(prefix)), keys_(keys) {}

  template <typename... Rest>
  bool Number(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Numbers(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Int(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool OddInt(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Bool(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Bools(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Flag(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Name(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Names(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Interval(const char* key, Rest&&...) {
    return Add(key);
  }
  template <typename... Rest>
  bool Scenario(const char* key, Rest&&...) {
    return Add(key);
  }
  bool Pose(const char* key, Eigen::Isometry3d&, const char* xyz_key, double,
            const std::array<FieldRange, 3>&, const FieldRange&, bool) {
    keys_->push_back(prefix_ + key + "." + xyz_key);
    keys_->push_back(prefix_ + key + ".rpy_deg");
    return false;
  }
  template <typename T>
  bool Map(const char* key, T&& child) {
    KeyCollector sub(prefix_ + key + ".", keys_);
    if constexpr (std::is_invocable_v<T&, KeyCollector&>) {
      child(sub);
    } else {
      child.VisitFields(sub);
    }
    return false;
  }
  void Check(bool, const std::string&) const {}
  void CheckKey(const char*, bool, const std::string&) const {}

 private:
  bool Add(const char* key) {
    keys_->push_back(prefix_ + key);
    return false;
  }
  std::string prefix_;
  std::vector<std::string>* keys_;
};

std::vector<std::string> ScenarioKeys() {
  Scenario s;
  std::vector<std::string> keys;
  KeyCollector root("", &keys);
  s.VisitBlocks(root);
  return keys;
}

// Whether `word` stands in `text` as a whole key name (not part of a longer one).
bool HasWord(const std::string& text, const std::string& word) {
  auto key_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool starts = at == 0 || !key_char(text[at - 1]);
    const bool ends = at + word.size() == text.size() || !key_char(text[at + word.size()]);
    if (starts && ends) return true;
  }
  return false;
}

// The first cells of the README's key tables.
std::vector<std::string> DocumentedRows() {
  std::ifstream in(test::SourcePath("scenarios/README.md"));
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    rows.push_back(line.substr(2, line.find(" |", 2) - 2));
  }
  return rows;
}

TEST(ScenarioFields, EveryKeyTheReadersVisitIsDocumented) {
  const std::vector<std::string> keys = ScenarioKeys();
  ASSERT_GT(keys.size(), 100u);
  const std::vector<std::string> rows = DocumentedRows();
  ASSERT_GT(rows.size(), 50u);
  std::set<std::string> seen;
  for (const std::string& key : keys) {
    EXPECT_TRUE(seen.insert(key).second) << key << " visited twice";
    // A row whose first cell names the key's block and the key itself (rows may group
    // keys: `registration.{fpfh,shot,cshot}.voxel_leaf_m`, `min_depth_m` / `max_depth_m`,
    // `tracker.head_target.{xyz_mm, rpy_deg}`).
    const std::string block = key.substr(0, key.find('.'));
    const std::string leaf = key.substr(key.rfind('.') + 1);
    bool documented = false;
    for (const std::string& row : rows) {
      documented = documented || (row.rfind("`" + block + ".", 0) == 0 && HasWord(row, leaf));
    }
    EXPECT_TRUE(documented) << key << " has no row in scenarios/README.md";
  }
}

}  // namespace
}  // namespace twinbench
