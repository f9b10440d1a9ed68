// COLMAP 3.8 database. The CREATE statements match what `colmap database_creator` makes, so
// either side may create the file. Blobs are row-major, native (little) endian, as COLMAP
// stores them.
#include "metricsfm/io/database.hpp"

#include <sqlite3.h>

#include <cmath>
#include <cstring>

#include "metricsfm/error.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace metricsfm {

std::uint64_t ImagePairToPairId(std::uint32_t id1, std::uint32_t id2) {
  if (id1 > id2) std::swap(id1, id2);
  return kMaxNumImages * static_cast<std::uint64_t>(id1) + id2;
}

std::pair<std::uint32_t, std::uint32_t> PairIdToImagePair(std::uint64_t pair_id) {
  const auto id2 = static_cast<std::uint32_t>(pair_id % kMaxNumImages);
  const auto id1 = static_cast<std::uint32_t>((pair_id - id2) / kMaxNumImages);
  return {id1, id2};
}

namespace {

const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB, prior_focal_length INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL, prior_qw REAL, prior_qx REAL, prior_qy REAL, prior_qz REAL, prior_tx REAL, prior_ty REAL, prior_tz REAL, CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647), FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);
CREATE TABLE IF NOT EXISTS keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB);
CREATE TABLE IF NOT EXISTS two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB, H BLOB, qvec BLOB, tvec BLOB);
)SQL";

// RAII statement; steps and binds with error checks that name the database.
class Statement {
 public:
  Statement(sqlite3_stmt* stmt, const Database& db) : stmt_(stmt), db_(db) {}
  ~Statement() { sqlite3_finalize(stmt_); }
  sqlite3_stmt* get() const { return stmt_; }

  void Bind(int i, std::int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); }
  void Bind(int i, double v) {
    Check(std::isnan(v) ? sqlite3_bind_null(stmt_, i) : sqlite3_bind_double(stmt_, i, v));
  }
  void Bind(int i, const std::string& s) {
    Check(sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT));
  }
  void BindBlob(int i, const void* data, std::size_t bytes) {
    Check(sqlite3_bind_blob64(stmt_, i, data, bytes, SQLITE_STATIC));
  }
  // True while rows come.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Check(rc);
    return false;
  }

  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const {
    return sqlite3_column_type(stmt_, col) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                           : sqlite3_column_double(stmt_, col);
  }
  std::string Text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  // Copies a blob that must hold exactly `bytes` bytes.
  void Blob(int col, void* dst, std::size_t bytes, const std::string& what) const {
    const auto n = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
    if (n != bytes)
      Fail(what + ": blob holds " + std::to_string(n) + " bytes, expected " + std::to_string(bytes));
    if (bytes) std::memcpy(dst, sqlite3_column_blob(stmt_, col), bytes);
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowBadInput(db_.path().string(), "", problem);
  }

 private:
  void Check(int rc) const {
    if (rc != SQLITE_OK && rc != SQLITE_ROW && rc != SQLITE_DONE)
      Fail(std::string("SQLite: ") + sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  sqlite3_stmt* stmt_;
  const Database& db_;
};

template <typename T>
std::vector<T> ReadMatrixBlob(const Statement& s, int rows_col, int cols_col, int data_col,
                              int expected_cols, const std::string& what) {
  const auto rows = s.Int(rows_col), cols = s.Int(cols_col);
  if (rows < 0 || cols < 0 || (rows > 0 && expected_cols > 0 && cols != expected_cols))
    s.Fail(what + ": " + std::to_string(rows) + " x " + std::to_string(cols) + " does not fit");
  std::vector<T> data(static_cast<std::size_t>(rows * cols));
  s.Blob(data_col, data.data(), data.size() * sizeof(T), what);
  return data;
}

}  // namespace

Database::Database(const std::filesystem::path& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    ThrowBadInput(path.string(), "", "cannot open database: " + msg);
  }
  char* err = nullptr;
  if (sqlite3_exec(db_, kSchema, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown";
    sqlite3_free(err);
    sqlite3_close(db_);
    db_ = nullptr;
    ThrowBadInput(path.string(), "", "not a COLMAP database: " + msg);
  }
}

Database::~Database() {
  if (db_) sqlite3_close(db_);
}

void Database::Fail(const std::string& what) const {
  ThrowBadInput(path_.string(), "", what + ": " + sqlite3_errmsg(db_));
}

sqlite3_stmt* Database::Prepare(const std::string& sql) const {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) Fail("SQL " + sql);
  return stmt;
}

void Database::BeginTransaction() {
  if (sqlite3_exec(db_, "BEGIN TRANSACTION", nullptr, nullptr, nullptr) != SQLITE_OK) Fail("BEGIN");
}
void Database::Rollback() {
  if (sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr) != SQLITE_OK) Fail("ROLLBACK");
}
void Database::Commit() {
  if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) Fail("COMMIT");
}

std::uint32_t Database::WriteCamera(const DatabaseCamera& c) {
  if (!c.camera.ParamsValid())
    throw Error(ErrorKind::kInternal, "WriteCamera: parameters do not fit the camera model");
  Statement s(Prepare(c.camera.camera_id == 0
                          ? "INSERT INTO cameras(model, width, height, params, prior_focal_length) VALUES(?,?,?,?,?)"
                          : "INSERT OR REPLACE INTO cameras(model, width, height, params, prior_focal_length, camera_id) VALUES(?,?,?,?,?,?)"),
              *this);
  s.Bind(1, static_cast<std::int64_t>(c.camera.model));
  s.Bind(2, static_cast<std::int64_t>(c.camera.width));
  s.Bind(3, static_cast<std::int64_t>(c.camera.height));
  s.BindBlob(4, c.camera.params.data(), c.camera.params.size() * sizeof(double));
  s.Bind(5, static_cast<std::int64_t>(c.prior_focal_length));
  if (c.camera.camera_id != 0) s.Bind(6, static_cast<std::int64_t>(c.camera.camera_id));
  s.Step();
  return static_cast<std::uint32_t>(sqlite3_last_insert_rowid(db_));
}

std::vector<DatabaseCamera> Database::ReadCameras() const {
  Statement s(Prepare("SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras ORDER BY camera_id"), *this);
  std::vector<DatabaseCamera> out;
  while (s.Step()) {
    DatabaseCamera c;
    c.camera.camera_id = static_cast<std::uint32_t>(s.Int(0));
    const auto info = FindCameraModel(static_cast<int>(s.Int(1)));
    if (!info) s.Fail("camera " + std::to_string(c.camera.camera_id) + ": unknown model id " + std::to_string(s.Int(1)));
    c.camera.model = info->id;
    c.camera.width = static_cast<std::uint64_t>(s.Int(2));
    c.camera.height = static_cast<std::uint64_t>(s.Int(3));
    c.camera.params.resize(static_cast<std::size_t>(info->num_params));
    s.Blob(4, c.camera.params.data(), c.camera.params.size() * sizeof(double),
           "camera " + std::to_string(c.camera.camera_id) + " params");
    c.prior_focal_length = s.Int(5) != 0;
    out.push_back(std::move(c));
  }
  return out;
}

std::uint32_t Database::WriteImage(const DatabaseImage& im) {
  Statement s(Prepare(im.image_id == 0
                          ? "INSERT INTO images(name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, prior_tx, prior_ty, prior_tz) VALUES(?,?,?,?,?,?,?,?,?)"
                          : "INSERT OR REPLACE INTO images(name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, prior_tx, prior_ty, prior_tz, image_id) VALUES(?,?,?,?,?,?,?,?,?,?)"),
              *this);
  s.Bind(1, im.name);
  s.Bind(2, static_cast<std::int64_t>(im.camera_id));
  for (int i = 0; i < 4; ++i) s.Bind(3 + i, im.prior_qvec[i]);
  for (int i = 0; i < 3; ++i) s.Bind(7 + i, im.prior_tvec[i]);
  if (im.image_id != 0) s.Bind(10, static_cast<std::int64_t>(im.image_id));
  s.Step();
  return static_cast<std::uint32_t>(sqlite3_last_insert_rowid(db_));
}

namespace {
DatabaseImage ImageFromRow(const Statement& s) {
  DatabaseImage im;
  im.image_id = static_cast<std::uint32_t>(s.Int(0));
  im.name = s.Text(1);
  im.camera_id = static_cast<std::uint32_t>(s.Int(2));
  for (int i = 0; i < 4; ++i) im.prior_qvec[i] = s.Real(3 + i);
  for (int i = 0; i < 3; ++i) im.prior_tvec[i] = s.Real(7 + i);
  return im;
}
constexpr const char* kImageColumns =
    "SELECT image_id, name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, prior_tx, prior_ty, prior_tz FROM images";
}  // namespace

std::vector<DatabaseImage> Database::ReadImages() const {
  Statement s(Prepare(std::string(kImageColumns) + " ORDER BY image_id"), *this);
  std::vector<DatabaseImage> out;
  while (s.Step()) out.push_back(ImageFromRow(s));
  return out;
}

std::optional<DatabaseImage> Database::FindImage(const std::string& name) const {
  Statement s(Prepare(std::string(kImageColumns) + " WHERE name = ?"), *this);
  s.Bind(1, name);
  if (!s.Step()) return std::nullopt;
  return ImageFromRow(s);
}

void Database::WriteKeypoints(std::uint32_t image_id, const Keypoints& k) {
  if (k.cols != 2 && k.cols != 4 && k.cols != 6)
    throw Error(ErrorKind::kInternal, "keypoints must have 2, 4 or 6 columns");
  Statement s(Prepare("INSERT OR REPLACE INTO keypoints(image_id, rows, cols, data) VALUES(?,?,?,?)"), *this);
  s.Bind(1, static_cast<std::int64_t>(image_id));
  s.Bind(2, static_cast<std::int64_t>(k.size()));
  s.Bind(3, static_cast<std::int64_t>(k.cols));
  s.BindBlob(4, k.data.data(), k.data.size() * sizeof(float));
  s.Step();
}

Keypoints Database::ReadKeypoints(std::uint32_t image_id) const {
  Statement s(Prepare("SELECT rows, cols, data FROM keypoints WHERE image_id = ?"), *this);
  s.Bind(1, static_cast<std::int64_t>(image_id));
  Keypoints k;
  if (!s.Step()) return k;
  k.cols = static_cast<int>(s.Int(1));
  if (s.Int(0) > 0 && k.cols != 2 && k.cols != 4 && k.cols != 6)
    s.Fail("keypoints of image " + std::to_string(image_id) + " have " + std::to_string(k.cols) + " columns");
  k.data = ReadMatrixBlob<float>(s, 0, 1, 2, 0, "keypoints of image " + std::to_string(image_id));
  return k;
}

void Database::WriteDescriptors(std::uint32_t image_id, const Descriptors& d) {
  Statement s(Prepare("INSERT OR REPLACE INTO descriptors(image_id, rows, cols, data) VALUES(?,?,?,?)"), *this);
  s.Bind(1, static_cast<std::int64_t>(image_id));
  s.Bind(2, static_cast<std::int64_t>(d.size()));
  s.Bind(3, static_cast<std::int64_t>(d.cols));
  s.BindBlob(4, d.data.data(), d.data.size());
  s.Step();
}

Descriptors Database::ReadDescriptors(std::uint32_t image_id) const {
  Statement s(Prepare("SELECT rows, cols, data FROM descriptors WHERE image_id = ?"), *this);
  s.Bind(1, static_cast<std::int64_t>(image_id));
  Descriptors d;
  if (!s.Step()) return d;
  d.cols = static_cast<int>(s.Int(1));
  d.data = ReadMatrixBlob<std::uint8_t>(s, 0, 1, 2, 0, "descriptors of image " + std::to_string(image_id));
  return d;
}

namespace {
// Matches for (id1, id2) with id1 > id2 are stored swapped.
FeatureMatches Oriented(FeatureMatches m, bool swapped) {
  if (swapped)
    for (auto& p : m) std::swap(p[0], p[1]);
  return m;
}
}  // namespace

void Database::WriteMatches(std::uint32_t id1, std::uint32_t id2, const FeatureMatches& m) {
  const auto stored = Oriented(m, id1 > id2);
  Statement s(Prepare("INSERT OR REPLACE INTO matches(pair_id, rows, cols, data) VALUES(?,?,?,?)"), *this);
  s.Bind(1, static_cast<std::int64_t>(ImagePairToPairId(id1, id2)));
  s.Bind(2, static_cast<std::int64_t>(stored.size()));
  s.Bind(3, std::int64_t{2});
  s.BindBlob(4, stored.data(), stored.size() * sizeof(stored[0]));
  s.Step();
}

FeatureMatches Database::ReadMatches(std::uint32_t id1, std::uint32_t id2) const {
  Statement s(Prepare("SELECT rows, cols, data FROM matches WHERE pair_id = ?"), *this);
  s.Bind(1, static_cast<std::int64_t>(ImagePairToPairId(id1, id2)));
  if (!s.Step()) return {};
  const auto flat = ReadMatrixBlob<std::uint32_t>(s, 0, 1, 2, 2, "matches");
  FeatureMatches m(flat.size() / 2);
  std::memcpy(m.data(), flat.data(), flat.size() * sizeof(std::uint32_t));
  return Oriented(std::move(m), id1 > id2);
}

namespace {
// The same geometry seen from the other image: matches swap, F and E transpose, H inverts and
// the relative pose inverts. COLMAP stores only id1 < id2 and converts like this.
TwoViewGeometry Swapped(TwoViewGeometry g) {
  g.inlier_matches = Oriented(std::move(g.inlier_matches), true);
  g.F.transposeInPlace();
  g.E.transposeInPlace();
  if (g.H.determinant() != 0) g.H = Eigen::Matrix3d(g.H.inverse());
  const Eigen::Matrix3d Rt = QuaternionToRotation(g.qvec).transpose();
  g.tvec = -(Rt * g.tvec);
  g.qvec = RotationToQuaternion(Rt);
  return g;
}
using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
}  // namespace

void Database::WriteTwoViewGeometry(std::uint32_t id1, std::uint32_t id2, const TwoViewGeometry& geometry) {
  const TwoViewGeometry g = id1 > id2 ? Swapped(geometry) : geometry;
  const RowMajor3d F = g.F, E = g.E, H = g.H;  // COLMAP stores 3x3 matrices row-major
  Statement s(Prepare("INSERT OR REPLACE INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, H, qvec, tvec) VALUES(?,?,?,?,?,?,?,?,?,?)"), *this);
  s.Bind(1, static_cast<std::int64_t>(ImagePairToPairId(id1, id2)));
  s.Bind(2, static_cast<std::int64_t>(g.inlier_matches.size()));
  s.Bind(3, std::int64_t{2});
  s.BindBlob(4, g.inlier_matches.data(), g.inlier_matches.size() * sizeof(g.inlier_matches[0]));
  s.Bind(5, static_cast<std::int64_t>(g.config));
  s.BindBlob(6, F.data(), 9 * sizeof(double));
  s.BindBlob(7, E.data(), 9 * sizeof(double));
  s.BindBlob(8, H.data(), 9 * sizeof(double));
  s.BindBlob(9, g.qvec.data(), 4 * sizeof(double));
  s.BindBlob(10, g.tvec.data(), 3 * sizeof(double));
  s.Step();
}

std::optional<TwoViewGeometry> Database::ReadTwoViewGeometry(std::uint32_t id1, std::uint32_t id2) const {
  Statement s(Prepare("SELECT rows, cols, data, config, F, E, H, qvec, tvec FROM two_view_geometries WHERE pair_id = ?"), *this);
  s.Bind(1, static_cast<std::int64_t>(ImagePairToPairId(id1, id2)));
  if (!s.Step()) return std::nullopt;
  TwoViewGeometry g;
  const auto flat = ReadMatrixBlob<std::uint32_t>(s, 0, 1, 2, 2, "two-view geometry matches");
  g.inlier_matches.resize(flat.size() / 2);
  std::memcpy(g.inlier_matches.data(), flat.data(), flat.size() * sizeof(std::uint32_t));
  g.config = static_cast<TwoViewConfig>(s.Int(3));
  // Blobs may be empty for degenerate pairs; the matrices then stay zero.
  auto read_optional = [&](int col, double* dst, std::size_t n, const char* what) {
    if (sqlite3_column_bytes(s.get(), col) > 0) s.Blob(col, dst, n * sizeof(double), what);
  };
  RowMajor3d F = RowMajor3d::Zero(), E = F, H = F;
  read_optional(4, F.data(), 9, "F");
  read_optional(5, E.data(), 9, "E");
  read_optional(6, H.data(), 9, "H");
  read_optional(7, g.qvec.data(), 4, "qvec");
  read_optional(8, g.tvec.data(), 3, "tvec");
  g.F = F;
  g.E = E;
  g.H = H;
  return id1 > id2 ? Swapped(std::move(g)) : g;
}

namespace {
std::vector<std::pair<std::uint64_t, std::size_t>> PairRows(Statement&& s) {
  std::vector<std::pair<std::uint64_t, std::size_t>> out;
  while (s.Step()) out.emplace_back(static_cast<std::uint64_t>(s.Int(0)), static_cast<std::size_t>(s.Int(1)));
  return out;
}
}  // namespace

std::vector<std::pair<std::uint64_t, std::size_t>> Database::MatchPairs() const {
  return PairRows(Statement(Prepare("SELECT pair_id, rows FROM matches ORDER BY pair_id"), *this));
}

std::vector<std::pair<std::uint64_t, std::size_t>> Database::TwoViewGeometryPairs() const {
  return PairRows(Statement(Prepare("SELECT pair_id, rows FROM two_view_geometries ORDER BY pair_id"), *this));
}

std::size_t Database::NumRows(const std::string& table) const {
  static const char* kTables[] = {"cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries"};
  bool known = false;
  for (const char* t : kTables) known |= table == t;
  if (!known) throw Error(ErrorKind::kInternal, "NumRows: unknown table " + table);
  Statement s(Prepare("SELECT COUNT(*) FROM " + table), *this);
  s.Step();
  return static_cast<std::size_t>(s.Int(0));
}

void Database::ClearMatches() {
  if (sqlite3_exec(db_, "DELETE FROM matches; DELETE FROM two_view_geometries;", nullptr, nullptr, nullptr) != SQLITE_OK)
    Fail("clearing matches");
}

}  // namespace metricsfm
