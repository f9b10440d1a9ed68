// PCD reading (ascii, binary, binary_compressed), strict about every header line and byte
// count. Our own rather than PCL's: bench/fuzz.sh found PCL 1.13's PCDReader crashing on an
// empty file and on corrupt binary_compressed data, and a reader of user files must not crash.
// Points with a non-finite coordinate are dropped: PCD uses NaN for "no return" in organised
// scans, so they are not errors there.
#include <cmath>
#include <cstring>
#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "text_tokens.hpp"

namespace metricsfm {
namespace {

struct PcdField {
  std::string name;
  char type = 'F';
  std::uint64_t size = 4, count = 1, offset = 0;  // offset within a point record
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0, point_step = 0;
  std::string data;
};

PcdHeader ReadHeader(std::istream& in, io_detail::TextLines& lines) {
  PcdHeader h;
  std::vector<std::string> names, types;
  std::vector<std::uint64_t> sizes, counts;
  bool have_width = false, have_points = false;
  std::string line;
  std::uint64_t header_bytes = 0;
  while (h.data.empty()) {
    if (!lines.NextRaw(line)) lines.Fail("PCD header has no DATA line");
    header_bytes += line.size() + 1;
    if (header_bytes > (1u << 20)) lines.Fail("PCD header longer than 1 MB");
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch > 0x7e) lines.Fail("PCD header holds a non-text byte");
    const auto t = io_detail::SplitWhitespace(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key(t[0]);
    auto numbers = [&](std::vector<std::uint64_t>& v) {
      for (std::size_t i = 1; i < t.size(); ++i) v.push_back(io_detail::ParseOrFail<std::uint64_t>(lines, t[i], key.c_str()));
    };
    auto single = [&](const char* what) {
      if (t.size() != 2) lines.Fail(std::string(what) + " takes one value");
      return io_detail::ParseOrFail<std::uint64_t>(lines, t[1], what);
    };
    if (key == "VERSION") continue;
    if (key == "VIEWPOINT") {
      if (t.size() != 8) lines.Fail("VIEWPOINT takes 7 numbers");
      for (std::size_t i = 1; i < 8; ++i) io_detail::ParseOrFail<double>(lines, t[i], "VIEWPOINT value");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t i = 1; i < t.size(); ++i) names.emplace_back(t[i]);
    } else if (key == "SIZE") {
      numbers(sizes);
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < t.size(); ++i) types.emplace_back(t[i]);
    } else if (key == "COUNT") {
      numbers(counts);
    } else if (key == "WIDTH") {
      h.width = single("WIDTH");
      have_width = true;
    } else if (key == "HEIGHT") {
      h.height = single("HEIGHT");
    } else if (key == "POINTS") {
      h.points = single("POINTS");
      have_points = true;
    } else if (key == "DATA" && t.size() == 2) {
      h.data = std::string(t[1]);
    } else {
      lines.Fail("unexpected PCD header line '" + line.substr(0, 60) + "'");
    }
  }
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    lines.Fail("unknown PCD DATA encoding '" + h.data + "'");
  if (names.empty()) lines.Fail("PCD header has no FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    lines.Fail("PCD header: SIZE, TYPE and COUNT must have one entry per field (" + std::to_string(names.size()) + ")");
  if (!have_width || !have_points) lines.Fail("PCD header needs WIDTH and POINTS");
  if (h.points == 0) lines.Fail("PCD file holds no points");
  if (h.width > (1ull << 32) || h.height > (1ull << 32) || h.width * h.height != h.points)
    lines.Fail("PCD header: WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
               " does not match POINTS " + std::to_string(h.points));
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f;
    f.name = names[i];
    f.type = types[i].size() == 1 ? types[i][0] : '?';
    f.size = sizes[i];
    f.count = counts[i];
    const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                    ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!ok) lines.Fail("PCD header: field '" + f.name + "' has TYPE " + types[i] + " with SIZE " + std::to_string(f.size));
    if (f.count == 0 || f.count > 4096) lines.Fail("PCD header: implausible COUNT for field '" + f.name + "'");
    f.offset = h.point_step;
    h.point_step += f.size * f.count;
    h.fields.push_back(f);
  }
  (void)in;
  return h;
}

double Value(const std::uint8_t* p, const PcdField& f) {
  switch (f.type) {
    case 'F': {
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      double v; std::memcpy(&v, p, 8); return v;
    }
    case 'I':
      switch (f.size) {
        case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
    default:
      switch (f.size) {
        case 1: return *p;
        case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
  }
}

PlyType PlyTypeOf(const PcdField& f) {
  if (f.type == 'F') return f.size == 8 ? PlyType::kFloat64 : PlyType::kFloat32;
  const bool s = f.type == 'I';
  switch (f.size) {
    case 1: return s ? PlyType::kInt8 : PlyType::kUInt8;
    case 2: return s ? PlyType::kInt16 : PlyType::kUInt16;
    case 4: return s ? PlyType::kInt32 : PlyType::kUInt32;
    default: return PlyType::kFloat64;  // 64-bit integers have no PLY type
  }
}

// LZF (liblzf's format, as PCL writes binary_compressed data), with every read and write
// bounds-checked. Returns the number of bytes produced, or -1 on corrupt input.
long LzfDecompress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out, std::size_t out_len) {
  const std::uint8_t* ip = in;
  const std::uint8_t* const in_end = in + in_len;
  std::uint8_t* op = out;
  std::uint8_t* const out_end = out + out_len;
  while (ip < in_end) {
    std::size_t ctrl = *ip++;
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len || static_cast<std::size_t>(out_end - op) < len) return -1;
      std::memcpy(op, ip, len);
      op += len;
      ip += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      std::size_t back = (ctrl & 0x1f) << 8;
      if (len == 7) {
        if (ip >= in_end) return -1;
        len += *ip++;
      }
      if (ip >= in_end) return -1;
      back += *ip++;
      len += 2;
      if (back + 1 > static_cast<std::size_t>(op - out) || static_cast<std::size_t>(out_end - op) < len) return -1;
      const std::uint8_t* ref = op - back - 1;
      for (std::size_t k = 0; k < len; ++k) *op++ = *ref++;  // may overlap: byte by byte
    }
  }
  return op - out;
}

// The data section as records of point_step bytes, one per point.
std::vector<std::uint8_t> ReadRecords(std::istream& in, io_detail::TextLines& lines, const PcdHeader& h,
                                      const std::string& name) {
  const std::uint64_t bytes = h.points * h.point_step;
  const auto here = in.tellg();
  in.seekg(0, std::ios::end);
  const std::uint64_t left = static_cast<std::uint64_t>(in.tellg() - here);
  in.seekg(here);
  std::vector<std::uint8_t> records;
  if (h.data == "binary") {
    if (left < bytes)
      ThrowBadInput(name, "byte " + std::to_string(static_cast<long long>(here)),
                    "header promises " + std::to_string(h.points) + " points of " + std::to_string(h.point_step) +
                        " bytes but only " + std::to_string(left) + " bytes follow");
    records.resize(bytes);
    in.read(reinterpret_cast<char*>(records.data()), static_cast<std::streamsize>(bytes));
    return records;
  }
  if (h.data == "binary_compressed") {
    std::uint32_t sizes[2] = {0, 0};  // compressed, uncompressed
    if (left < 8 || !in.read(reinterpret_cast<char*>(sizes), 8))
      ThrowBadInput(name, "data", "compressed PCD data is missing its size header");
    if (sizes[1] != bytes)
      ThrowBadInput(name, "data", "compressed PCD data unpacks to " + std::to_string(sizes[1]) + " bytes, the header needs " +
                                      std::to_string(bytes));
    if (sizes[0] > left - 8) ThrowBadInput(name, "data", "compressed PCD data is truncated");
    std::vector<std::uint8_t> packed(sizes[0]), planar(bytes);
    in.read(reinterpret_cast<char*>(packed.data()), sizes[0]);
    if (LzfDecompress(packed.data(), packed.size(), planar.data(), planar.size()) != static_cast<long>(bytes))
      ThrowBadInput(name, "data", "compressed PCD data is corrupt");
    // Compressed data is stored field by field; interleave it into records.
    records.resize(bytes);
    std::uint64_t src = 0;
    for (const auto& f : h.fields) {
      const std::uint64_t fb = f.size * f.count;
      for (std::uint64_t i = 0; i < h.points; ++i, src += fb)
        std::memcpy(records.data() + i * h.point_step + f.offset, planar.data() + src, fb);
    }
    return records;
  }
  // ascii: one line per point, one number per field element.
  records.resize(bytes);
  std::uint64_t per_point = 0;
  for (const auto& f : h.fields) per_point += f.count;
  std::string line;
  for (std::uint64_t i = 0; i < h.points; ++i) {
    if (!lines.NextData(line))
      lines.Fail("header promises " + std::to_string(h.points) + " points but the file ends after " + std::to_string(i));
    const auto t = io_detail::SplitWhitespace(line);
    if (t.size() != per_point) lines.Fail("expected " + std::to_string(per_point) + " values, found " + std::to_string(t.size()));
    std::size_t k = 0;
    for (const auto& f : h.fields)
      for (std::uint64_t c = 0; c < f.count; ++c, ++k) {
        double v = 0;
        if (!io_detail::ParseNumber(t[k], v)) {
          if (t[k] == "nan" || t[k] == "NaN" || t[k] == "-nan") v = std::numeric_limits<double>::quiet_NaN();
          else lines.Fail("'" + std::string(t[k]) + "' is not a number");
        }
        std::uint8_t* dst = records.data() + i * h.point_step + f.offset + c * f.size;
        if (f.type == 'F' && f.size == 4) { const float x = static_cast<float>(v); std::memcpy(dst, &x, 4); }
        else if (f.type == 'F') std::memcpy(dst, &v, 8);
        else if (f.type == 'I') { const auto x = static_cast<std::int64_t>(v); std::memcpy(dst, &x, f.size); }
        else { const auto x = static_cast<std::uint64_t>(v < 0 ? 0 : v); std::memcpy(dst, &x, f.size); }
      }
  }
  return records;
}

}  // namespace

PointCloud ReadPcd(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  io_detail::TextLines lines(in, path.string());
  const PcdHeader h = ReadHeader(in, lines);
  const std::vector<std::uint8_t> records = ReadRecords(in, lines, h, path.string());

  const PcdField* xyz[3] = {nullptr, nullptr, nullptr};
  const PcdField* nrm[3] = {nullptr, nullptr, nullptr};
  const PcdField* rgb = nullptr;
  std::vector<const PcdField*> others;
  for (const auto& f : h.fields) {
    const char* axes[3] = {"x", "y", "z"};
    const char* normals[3] = {"normal_x", "normal_y", "normal_z"};
    bool used = false;
    for (int k = 0; k < 3; ++k) {
      if (f.name == axes[k]) { xyz[k] = &f; used = true; }
      if (f.name == normals[k]) { nrm[k] = &f; used = true; }
    }
    if ((f.name == "rgb" || f.name == "rgba") && f.size == 4) { rgb = &f; used = true; }
    if (!used && f.name != "_" && f.count == 1) others.push_back(&f);
  }
  if (!xyz[0] || !xyz[1] || !xyz[2]) ThrowBadInput(path.string(), "header", "PCD has no x, y, z fields");

  PointCloud cloud;
  const bool has_normals = nrm[0] && nrm[1] && nrm[2];
  for (const auto* f : others) cloud.AddField(f->name, PlyTypeOf(*f));
  const auto n = static_cast<std::size_t>(h.points);
  cloud.positions.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = records.data() + i * h.point_step;
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(Value(rec + xyz[k]->offset, *xyz[k]));
    if (!p.allFinite()) continue;
    cloud.positions.push_back(p);
    if (has_normals) {
      Eigen::Vector3f q;
      for (int k = 0; k < 3; ++k) q[k] = static_cast<float>(Value(rec + nrm[k]->offset, *nrm[k]));
      cloud.normals.push_back(q);
    }
    if (rgb) {
      std::uint32_t packed;  // colour packed as 0x00RRGGBB in a float or uint32
      std::memcpy(&packed, rec + rgb->offset, 4);
      cloud.colors.push_back({static_cast<std::uint8_t>((packed >> 16) & 0xff), static_cast<std::uint8_t>((packed >> 8) & 0xff),
                              static_cast<std::uint8_t>(packed & 0xff)});
    }
    for (std::size_t k = 0; k < others.size(); ++k) cloud.fields[k].values.push_back(Value(rec + others[k]->offset, *others[k]));
  }
  return cloud;
}

}  // namespace metricsfm
