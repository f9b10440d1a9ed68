// What every options struct shares: one listing of its fields (name and value) that feeds both
// the stage's resume fingerprint and the options recorded in report.json, and the checks that
// its Check() runs, which throw the usage error (exit 2) in the user's terms.
#pragma once

#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace metricsfm {

class OptionList {
 public:
  using Value = std::variant<bool, long long, double, std::string>;
  struct Item {
    std::string name;
    Value value;
  };

  OptionList& Add(const std::string& name, bool v);
  OptionList& Add(const std::string& name, int v);
  OptionList& Add(const std::string& name, unsigned v);
  OptionList& Add(const std::string& name, std::size_t v);
  OptionList& Add(const std::string& name, double v);
  OptionList& Add(const std::string& name, const std::string& v);
  OptionList& Add(const std::string& name, const char* v);
  OptionList& Add(const std::string& name, const std::filesystem::path& v);
  OptionList& Add(const std::string& name, const std::vector<double>& v);
  // Every item of `other`, named "<prefix>.<name>".
  OptionList& Append(const std::string& prefix, const OptionList& other);

  const std::vector<Item>& items() const { return items_; }
  bool empty() const { return items_.empty(); }
  // "name=value;..." with doubles at full precision: the text fingerprints digest.
  std::string Text() const;

 private:
  OptionList& Add(const std::string& name, long long v, int);
  std::vector<Item> items_;
};

// Checks for Check() functions. `name` is how the user knows the option (its flag, e.g.
// "--sift-contrast", or "MvsOptions.window_radius" where no flag binds it). Each rejects NaN and
// infinity and throws Error(kUsage, "<name> must be ... (got <value>)").
void CheckRange(const std::string& name, double value, double lo, double hi);
void CheckRange(const std::string& name, int value, int lo, int hi);
void CheckPositive(const std::string& name, double value);      // > 0 and finite
void CheckNonNegative(const std::string& name, double value);   // >= 0 and finite
void CheckLess(const std::string& lo_name, double lo, const std::string& hi_name, double hi);  // lo < hi
// A thread count: 0 (all cores) up to kMaxThreads.
constexpr int kMaxThreads = 256;
void CheckThreads(const std::string& name, int threads);

}  // namespace metricsfm
