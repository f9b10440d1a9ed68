// scenes.csv: RFC 4180 records, a header naming the columns, one scene per row. Every row is
// checked before any scene runs, and every problem is reported, so a user fixes the file once.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>

#include "metricsfm/batch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

struct Record {
  int row = 0;
  std::vector<std::string> fields;
};

// Splits CSV text into records. Quoted fields keep commas, doubled quotes and line breaks;
// a lone CR or CRLF ends a record as LF does. False (with `error`) for an unterminated quote.
bool SplitRecords(const std::string& text, std::vector<Record>& records, std::string& error) {
  Record current;
  current.row = 1;
  std::string field;
  bool quoted = false, field_started = false;
  int row = 1;
  auto end_field = [&] {
    current.fields.push_back(field);
    field.clear();
    field_started = false;
  };
  auto end_record = [&] {
    end_field();
    records.push_back(current);
    current = Record{};
    current.row = ++row;
  };
  std::size_t i = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // a spreadsheet's UTF-8 byte order mark
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && !field_started) {
      quoted = field_started = true;
    } else if (c == ',') {
      end_field();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) {
    error = "a quoted field that starts in row " + std::to_string(current.row) + " is never closed";
    return false;
  }
  if (!field.empty() || !current.fields.empty()) end_record();
  return true;
}

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

fs::path Resolve(const fs::path& base, const std::string& cell) {
  fs::path p(cell);
  if (cell == "~" || cell.rfind("~/", 0) == 0) {  // the user's home, as a shell would expand it
    if (const char* home = std::getenv("HOME")) p = fs::path(home) / cell.substr(std::min<std::size_t>(2, cell.size()));
  }
  if (p.is_relative()) p = base / p;
  return p.lexically_normal();
}

class RowChecker {
 public:
  RowChecker(const std::map<std::string, int>& columns, const fs::path& base, const RunOptionsCheck& check, Manifest& out)
      : columns_(columns), base_(base), check_(check), out_(out) {}

  void Check(const Record& r, std::map<std::string, int>& first_row_of_id) {
    row_ = r.row;
    fields_ = &r.fields;
    BatchScene s;
    s.row = r.row;
    s.id = Cell("id");
    if (s.id.empty()) Problem("id", "empty: every scene needs an id (its folder under --out)");
    else if (!IsSafeSceneId(s.id))
      Problem("id", "'" + s.id + "' is not a safe folder name (1-100 of A-Z a-z 0-9 . _ -, not starting with . or -)");
    else if (auto [it, fresh] = first_row_of_id.emplace(s.id, r.row); !fresh)
      Problem("id", "'" + s.id + "' is also the id of row " + std::to_string(it->second));
    const std::string images = Cell("images"), video = Cell("video");
    if (images.empty() == video.empty())
      Problem(images.empty() ? "images" : "video", images.empty() ? "give images (a folder) or video (a file)"
                                                                   : "give images or video, not both");
    if (!images.empty()) s.images = Existing("images", images, true);
    if (!video.empty()) s.video = Existing("video", video, false);
    if (const std::string ref = Cell("reference"); !ref.empty()) s.reference = Existing("reference", ref, false);
    if (const std::string poses = Cell("reference_poses"); !poses.empty())
      s.reference_poses = Existing("reference_poses", poses, std::nullopt);  // a file or a model folder
    CheckOptions(Cell("options"), s.options);
    if (!failed_) out_.scenes.push_back(std::move(s));
  }

 private:
  std::string Cell(const std::string& column) const {
    const auto it = columns_.find(column);
    if (it == columns_.end() || it->second >= static_cast<int>(fields_->size())) return "";
    return Trim((*fields_)[it->second]);
  }
  void Problem(const std::string& column, const std::string& message) {
    out_.problems.push_back({row_, column, message});
    failed_ = true;
  }
  // folder: true a folder, false a file, nullopt either.
  fs::path Existing(const std::string& column, const std::string& cell, std::optional<bool> folder) {
    const fs::path p = Resolve(base_, cell);
    std::error_code ec;
    const bool ok = !folder ? fs::exists(p, ec) : *folder ? fs::is_directory(p, ec) : fs::is_regular_file(p, ec);
    if (!ok) Problem(column, (!folder ? "no such file or folder " : *folder ? "no such folder " : "no such file ") + p.string());
    return p;
  }
  void CheckOptions(const std::string& cell, std::vector<std::string>& words) {
    std::string error;
    if (!SplitOptions(cell, words, error)) return Problem("options", error);
    static const std::set<std::string> kBatchOwned = {"--workspace", "-w", "--images", "--video", "--quiet", "-q"};
    for (const auto& w : words) {
      const std::string flag = w.substr(0, w.find('='));
      if (kBatchOwned.count(flag))
        return Problem("options", flag + " is set by the batch for each scene (use the images/video columns)");
    }
    if (check_) {
      if (const std::string bad = check_(words); !bad.empty()) Problem("options", bad);
    }
  }

  const std::map<std::string, int>& columns_;
  const fs::path& base_;
  const RunOptionsCheck& check_;
  Manifest& out_;
  int row_ = 0;
  const std::vector<std::string>* fields_ = nullptr;
  bool failed_ = false;
};

}  // namespace

std::string ManifestProblem::Text() const {
  std::string t = row > 0 ? "row " + std::to_string(row) : "manifest";
  if (!column.empty()) t += ", " + column;
  return t + ": " + message;
}

bool IsSafeSceneId(const std::string& id) {
  if (id.empty() || id.size() > 100 || id[0] == '.' || id[0] == '-') return false;
  for (const char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

bool SplitOptions(const std::string& cell, std::vector<std::string>& words, std::string& error) {
  words.clear();
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (std::size_t i = 0; i < cell.size(); ++i) {
    const char c = cell[i];
    if (quote == '\'') {
      if (c == '\'') quote = 0; else word += c;
    } else if (quote == '"') {
      if (c == '"') quote = 0;
      else if (c == '\\' && i + 1 < cell.size() && (cell[i + 1] == '"' || cell[i + 1] == '\\')) word += cell[++i];
      else word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == '\\' && i + 1 < cell.size()) {
      word += cell[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote) {
    error = std::string("unterminated ") + (quote == '"' ? "double" : "single") + " quote";
    return false;
  }
  if (in_word) words.push_back(word);
  return true;
}

Manifest ParseManifest(const std::string& text, const fs::path& base_dir, const RunOptionsCheck& check_options) {
  Manifest m;
  std::vector<Record> records;
  std::string error;
  if (!SplitRecords(text, records, error)) {
    m.problems.push_back({0, "", error});
    return m;
  }
  if (records.empty()) {
    m.problems.push_back({0, "", "empty: it needs a header row (id,images,video,reference,reference_poses,options)"});
    return m;
  }
  std::map<std::string, int> columns;
  for (std::size_t c = 0; c < records[0].fields.size(); ++c) {
    const std::string name = Trim(records[0].fields[c]);
    if (!name.empty() && !columns.emplace(name, static_cast<int>(c)).second)
      m.problems.push_back({1, name, "the column is named twice in the header"});
  }
  for (const char* needed : {"id"})
    if (!columns.count(needed)) m.problems.push_back({1, needed, "the header has no such column"});
  if (!columns.count("images") && !columns.count("video"))
    m.problems.push_back({1, "images", "the header needs an images or a video column"});
  if (!m.problems.empty()) return m;

  std::map<std::string, int> first_row_of_id;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const Record& rec = records[r];
    bool blank = true;
    for (const auto& f : rec.fields) blank = blank && Trim(f).empty();
    if (blank) continue;
    if (rec.fields.size() > records[0].fields.size()) {
      m.problems.push_back({rec.row, "", std::to_string(rec.fields.size()) + " fields, the header has " +
                                             std::to_string(records[0].fields.size()) + " (quote a cell that holds a comma)"});
      continue;
    }
    RowChecker(columns, base_dir, check_options, m).Check(rec, first_row_of_id);
  }
  if (m.scenes.empty() && m.problems.empty()) m.problems.push_back({0, "", "no scenes: every row after the header is empty"});
  return m;
}

}  // namespace metricsfm
