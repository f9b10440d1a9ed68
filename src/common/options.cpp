#include "metricsfm/options.hpp"

#include <cmath>
#include <cstdio>

#include "metricsfm/error.hpp"

namespace metricsfm {
namespace {

std::string Shown(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] void Reject(const std::string& name, const std::string& rule, const std::string& got) {
  throw Error(ErrorKind::kUsage, name + " must be " + rule + " (got " + got + ")");
}

}  // namespace

OptionList& OptionList::Add(const std::string& name, bool v) {
  items_.push_back({name, v});
  return *this;
}
OptionList& OptionList::Add(const std::string& name, int v) { return Add(name, static_cast<long long>(v), 0); }
OptionList& OptionList::Add(const std::string& name, unsigned v) { return Add(name, static_cast<long long>(v), 0); }
OptionList& OptionList::Add(const std::string& name, std::size_t v) { return Add(name, static_cast<long long>(v), 0); }
OptionList& OptionList::Add(const std::string& name, long long v, int) {
  items_.push_back({name, v});
  return *this;
}
OptionList& OptionList::Add(const std::string& name, double v) {
  items_.push_back({name, v});
  return *this;
}
OptionList& OptionList::Add(const std::string& name, const std::string& v) {
  items_.push_back({name, v});
  return *this;
}
OptionList& OptionList::Add(const std::string& name, const char* v) { return Add(name, std::string(v)); }
OptionList& OptionList::Add(const std::string& name, const std::filesystem::path& v) { return Add(name, v.string()); }
OptionList& OptionList::Add(const std::string& name, const std::vector<double>& v) {
  std::string s;
  char buf[40];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%.17g", x);
    s += (s.empty() ? "" : ",") + std::string(buf);
  }
  return Add(name, s);
}

OptionList& OptionList::Append(const std::string& prefix, const OptionList& other) {
  for (const auto& it : other.items_) items_.push_back({prefix + "." + it.name, it.value});
  return *this;
}

std::string OptionList::Text() const {
  std::string s;
  char buf[40];
  for (const auto& it : items_) {
    s += it.name + "=";
    if (const bool* b = std::get_if<bool>(&it.value)) s += *b ? "true" : "false";
    else if (const long long* i = std::get_if<long long>(&it.value)) s += std::to_string(*i);
    else if (const double* d = std::get_if<double>(&it.value)) {
      std::snprintf(buf, sizeof buf, "%.17g", *d);
      s += buf;
    } else s += std::get<std::string>(it.value);
    s += ";";
  }
  return s;
}

void CheckRange(const std::string& name, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) Reject(name, Shown(lo) + " to " + Shown(hi), Shown(value));
}

void CheckRange(const std::string& name, int value, int lo, int hi) {
  if (value < lo || value > hi) Reject(name, std::to_string(lo) + " to " + std::to_string(hi), std::to_string(value));
}

void CheckPositive(const std::string& name, double value) {
  if (!std::isfinite(value) || value <= 0) Reject(name, "a positive number", Shown(value));
}

void CheckNonNegative(const std::string& name, double value) {
  if (!std::isfinite(value) || value < 0) Reject(name, "a number >= 0", Shown(value));
}

void CheckLess(const std::string& lo_name, double lo, const std::string& hi_name, double hi) {
  if (!(lo < hi)) throw Error(ErrorKind::kUsage, lo_name + " (" + Shown(lo) + ") must be less than " + hi_name + " (" + Shown(hi) + ")");
}

void CheckThreads(const std::string& name, int threads) {
  if (threads < 0 || threads > kMaxThreads)
    Reject(name, "0 (all cores) to " + std::to_string(kMaxThreads), std::to_string(threads));
}

}  // namespace metricsfm
