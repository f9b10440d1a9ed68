// PLY (Turk 1994) as CloudCompare, MeshLab and COLMAP write it. Binary vertex data is read in
// blocks and converted column by column into the cloud's arrays, so large files stream at disk
// speed with one buffer of a few MB. The writer is ply_write.cpp.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "byte_order.hpp"
#include "text_tokens.hpp"

namespace metricsfm {

int PlyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8: case PlyType::kUInt8: return 1;
    case PlyType::kInt16: case PlyType::kUInt16: return 2;
    case PlyType::kInt32: case PlyType::kUInt32: case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

const char* PlyTypeName(PlyType t) {
  switch (t) {
    case PlyType::kInt8: return "char";
    case PlyType::kUInt8: return "uchar";
    case PlyType::kInt16: return "short";
    case PlyType::kUInt16: return "ushort";
    case PlyType::kInt32: return "int";
    case PlyType::kUInt32: return "uint";
    case PlyType::kFloat32: return "float";
    case PlyType::kFloat64: return "double";
  }
  return "?";
}

namespace {

bool ParsePlyType(std::string_view s, PlyType& t) {
  static const std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUInt8},
      {"uint8", PlyType::kUInt8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16}, {"uint16", PlyType::kUInt16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUInt32},     {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, v] : kNames)
    if (n == s) { t = v; return true; }
  return false;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
  bool fixed_size() const {
    return std::none_of(props.begin(), props.end(), [](const auto& p) { return p.is_list; });
  }
  std::size_t record_size() const {
    std::size_t n = 0;
    for (const auto& p : props) n += static_cast<std::size_t>(PlyTypeSize(p.type));
    return n;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::uint64_t bytes = 0;  // header length including "end_header\n"
};

PlyHeader ParseHeader(io_detail::TextLines& lines, const std::string& name) {
  PlyHeader h;
  std::string line;
  if (!lines.NextRaw(line) || line != "ply") ThrowBadInput(name, "byte 0", "not a PLY file (no 'ply' magic)");
  h.bytes = line.size() + 1;
  bool have_format = false;
  for (;;) {
    if (!lines.NextRaw(line)) lines.Fail("PLY header has no end_header");
    h.bytes += line.size() + 1;
    if (h.bytes > (1u << 20)) lines.Fail("PLY header longer than 1 MB");
    const auto t = io_detail::SplitWhitespace(line);
    if (t.empty()) continue;
    if (t[0] == "end_header") break;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3) lines.Fail("bad format line");
      if (t[1] == "ascii") h.format = PlyFormat::kAscii;
      else if (t[1] == "binary_little_endian") h.format = PlyFormat::kBinaryLittleEndian;
      else if (t[1] == "binary_big_endian") h.format = PlyFormat::kBinaryBigEndian;
      else lines.Fail("unknown PLY format '" + std::string(t[1]) + "'");
      have_format = true;
    } else if (t[0] == "element") {
      if (t.size() != 3) lines.Fail("bad element line");
      PlyElement e;
      e.name = std::string(t[1]);
      e.count = io_detail::ParseOrFail<std::uint64_t>(lines, t[2], "element count");
      h.elements.push_back(std::move(e));
    } else if (t[0] == "property") {
      if (h.elements.empty()) lines.Fail("property before any element");
      PlyProperty p;
      if (t.size() == 3) {
        if (!ParsePlyType(t[1], p.type)) lines.Fail("unknown property type '" + std::string(t[1]) + "'");
        p.name = std::string(t[2]);
      } else if (t.size() == 5 && t[1] == "list") {
        p.is_list = true;
        if (!ParsePlyType(t[2], p.count_type) || !ParsePlyType(t[3], p.type))
          lines.Fail("unknown list property type");
        if (p.count_type == PlyType::kFloat32 || p.count_type == PlyType::kFloat64)
          lines.Fail("list count type must be an integer type");
        p.name = std::string(t[4]);
      } else {
        lines.Fail("bad property line");
      }
      h.elements.back().props.push_back(std::move(p));
    } else {
      lines.Fail("unexpected PLY header line '" + line + "'");
    }
  }
  if (!have_format) ThrowBadInput(name, "header", "PLY header has no format line");
  return h;
}

template <typename T>
T LoadValue(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return swap ? io_detail::SwapBytes(v) : v;
}

double LoadAsDouble(PlyType t, const char* p, bool swap) {
  switch (t) {
    case PlyType::kInt8: return LoadValue<std::int8_t>(p, swap);
    case PlyType::kUInt8: return LoadValue<std::uint8_t>(p, swap);
    case PlyType::kInt16: return LoadValue<std::int16_t>(p, swap);
    case PlyType::kUInt16: return LoadValue<std::uint16_t>(p, swap);
    case PlyType::kInt32: return LoadValue<std::int32_t>(p, swap);
    case PlyType::kUInt32: return LoadValue<std::uint32_t>(p, swap);
    case PlyType::kFloat32: return LoadValue<float>(p, swap);
    case PlyType::kFloat64: return LoadValue<double>(p, swap);
  }
  return 0;
}

// Where a vertex property goes in the cloud.
struct Sink {
  enum Kind { kPos, kNormal, kColor, kField, kSkip } kind = kSkip;
  int component = 0;  // 0..2 for position, normal, colour; field index for kField
};

Sink SinkFor(const std::string& n) {
  if (n == "x") return {Sink::kPos, 0};
  if (n == "y") return {Sink::kPos, 1};
  if (n == "z") return {Sink::kPos, 2};
  if (n == "nx" || n == "normal_x") return {Sink::kNormal, 0};
  if (n == "ny" || n == "normal_y") return {Sink::kNormal, 1};
  if (n == "nz" || n == "normal_z") return {Sink::kNormal, 2};
  if (n == "red" || n == "r" || n == "diffuse_red") return {Sink::kColor, 0};
  if (n == "green" || n == "g" || n == "diffuse_green") return {Sink::kColor, 1};
  if (n == "blue" || n == "b" || n == "diffuse_blue") return {Sink::kColor, 2};
  return {Sink::kField, -1};
}

class VertexDecoder {
 public:
  VertexDecoder(const PlyElement& e, PointCloud& cloud, const std::string& name) : cloud_(cloud) {
    int have[3] = {0, 0, 0};
    bool normals = false, colors = false;
    for (const auto& p : e.props) {
      if (p.is_list) ThrowBadInput(name, "header", "list property '" + p.name + "' in the vertex element is not supported");
      Sink s = SinkFor(p.name);
      if (s.kind == Sink::kPos) have[s.component]++;
      if (s.kind == Sink::kNormal) normals = true;
      if (s.kind == Sink::kColor) colors = true;
      if (s.kind == Sink::kField) {
        s.component = static_cast<int>(cloud.fields.size());
        cloud.AddField(p.name, p.type);
      }
      sinks_.push_back(s);
      types_.push_back(p.type);
    }
    if (have[0] != 1 || have[1] != 1 || have[2] != 1)
      ThrowBadInput(name, "header", "vertex element needs exactly one each of x, y, z");
    const auto n = static_cast<std::size_t>(e.count);
    cloud.positions.resize(n);
    if (normals) cloud.normals.assign(n, Eigen::Vector3f::Zero());
    if (colors) cloud.colors.assign(n, {0, 0, 0});
    for (auto& f : cloud.fields) f.values.resize(n);
  }

  void Store(std::size_t i, std::size_t prop, double v) {
    const Sink& s = sinks_[prop];
    switch (s.kind) {
      case Sink::kPos: cloud_.positions[i][s.component] = static_cast<float>(v); break;
      case Sink::kNormal: cloud_.normals[i][s.component] = static_cast<float>(v); break;
      case Sink::kColor: {
        // Float colours are in [0, 1] by convention.
        const bool is_float = types_[prop] == PlyType::kFloat32 || types_[prop] == PlyType::kFloat64;
        const double c = is_float ? v * 255.0 : v;
        cloud_.colors[i][static_cast<std::size_t>(s.component)] = static_cast<std::uint8_t>(std::clamp(std::lround(c), 0l, 255l));
        break;
      }
      case Sink::kField: cloud_.fields[static_cast<std::size_t>(s.component)].values[i] = v; break;
      case Sink::kSkip: break;
    }
  }

  // Converts `n` packed binary records starting at vertex `first`, column by column.
  void StoreBlock(const char* buf, std::size_t first, std::size_t n, std::size_t record, bool swap) {
    std::size_t offset = 0;
    for (std::size_t k = 0; k < sinks_.size(); ++k) {
      const PlyType t = types_[k];
      const Sink& s = sinks_[k];
      if (t == PlyType::kFloat32 && !swap && (s.kind == Sink::kPos || s.kind == Sink::kNormal)) {
        auto& arr = s.kind == Sink::kPos ? cloud_.positions : cloud_.normals;
        for (std::size_t i = 0; i < n; ++i)
          std::memcpy(&arr[first + i][s.component], buf + i * record + offset, 4);
      } else if (t == PlyType::kUInt8 && s.kind == Sink::kColor) {
        for (std::size_t i = 0; i < n; ++i)
          cloud_.colors[first + i][static_cast<std::size_t>(s.component)] = static_cast<std::uint8_t>(buf[i * record + offset]);
      } else {
        for (std::size_t i = 0; i < n; ++i) Store(first + i, k, LoadAsDouble(t, buf + i * record + offset, swap));
      }
      offset += static_cast<std::size_t>(PlyTypeSize(t));
    }
  }

  std::size_t num_props() const { return sinks_.size(); }
  PlyType type(std::size_t k) const { return types_[k]; }

 private:
  PointCloud& cloud_;
  std::vector<Sink> sinks_;
  std::vector<PlyType> types_;
};

// Skips one element of any layout (binary).
void SkipBinaryElement(std::istream& in, const PlyElement& e, bool swap, const std::string& name,
                       std::uint64_t& offset) {
  if (e.fixed_size()) {
    const std::uint64_t bytes = e.count * e.record_size();
    in.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    offset += bytes;
    if (!in) ThrowBadInput(name, "byte " + std::to_string(offset), "file ends inside element '" + e.name + "'");
    return;
  }
  char buf[8];
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (const auto& p : e.props) {
      std::uint64_t n = 1;
      if (p.is_list) {
        const auto cs = static_cast<std::size_t>(PlyTypeSize(p.count_type));
        if (!in.read(buf, static_cast<std::streamsize>(cs)))
          ThrowBadInput(name, "byte " + std::to_string(offset), "file ends inside element '" + e.name + "' " + std::to_string(i));
        offset += cs;
        const double c = LoadAsDouble(p.count_type, buf, swap);
        if (c < 0) ThrowBadInput(name, "byte " + std::to_string(offset), "negative list length");
        n = static_cast<std::uint64_t>(c);
      }
      const std::uint64_t bytes = n * static_cast<std::uint64_t>(PlyTypeSize(p.type));
      in.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
      offset += bytes;
      if (!in) ThrowBadInput(name, "byte " + std::to_string(offset), "file ends inside element '" + e.name + "' " + std::to_string(i));
    }
  }
}

void CheckFinite(const PointCloud& cloud, const std::string& name) {
  for (std::size_t i = 0; i < cloud.positions.size(); ++i)
    if (!cloud.positions[i].allFinite())
      ThrowBadInput(name, "vertex " + std::to_string(i), "coordinate is NaN or infinite");
}

void ReadBinaryVertices(std::istream& in, const PlyElement& e, VertexDecoder& dec, bool swap,
                        const std::string& name, std::uint64_t& offset) {
  const std::size_t record = e.record_size();
  const std::size_t block = std::max<std::size_t>(1, (4u << 20) / std::max<std::size_t>(record, 1));
  std::vector<char> buf(block * record);
  for (std::uint64_t done = 0; done < e.count;) {
    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(block, e.count - done));
    in.read(buf.data(), static_cast<std::streamsize>(n * record));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got != n * record)
      ThrowBadInput(name, "byte " + std::to_string(offset + got),
                    "header promises " + std::to_string(e.count) + " vertices but the file ends after " +
                        std::to_string(done + got / record));
    dec.StoreBlock(buf.data(), static_cast<std::size_t>(done), n, record, swap);
    done += n;
    offset += got;
  }
}

void ReadAsciiElement(io_detail::TextLines& lines, const PlyElement& e, VertexDecoder* dec) {
  std::string line;
  for (std::uint64_t i = 0; i < e.count; ++i) {
    if (!lines.NextRaw(line))
      lines.Fail("header promises " + std::to_string(e.count) + " " + e.name + " elements but the file ends after " + std::to_string(i));
    if (!dec) continue;  // other elements (faces, ...) are one line each
    const auto t = io_detail::SplitWhitespace(line);
    if (t.size() != dec->num_props())
      lines.Fail("vertex has " + std::to_string(t.size()) + " values, header says " + std::to_string(dec->num_props()));
    for (std::size_t k = 0; k < t.size(); ++k) {
      double v;
      if (!io_detail::ParseNumber(t[k], v)) {
        // NaN spelled as "nan" is read as NaN so the finiteness check can name it.
        if (t[k] == "nan" || t[k] == "-nan" || t[k] == "NaN") v = std::numeric_limits<double>::quiet_NaN();
        else lines.Fail("'" + std::string(t[k]) + "' is not a number");
      }
      dec->Store(static_cast<std::size_t>(i), k, v);
    }
  }
}

}  // namespace

PointCloud ReadPly(std::istream& in, const std::string& name) {
  io_detail::TextLines lines(in, name);
  const PlyHeader h = ParseHeader(lines, name);
  const bool swap = h.format == PlyFormat::kBinaryBigEndian;
  PointCloud cloud;
  bool found = false;
  std::uint64_t offset = h.bytes;
  for (const auto& e : h.elements) {
    const bool is_vertex = e.name == "vertex" && !found;
    if (is_vertex) {
      // Refuse counts the rest of the file cannot hold before allocating for them.
      const auto here = in.tellg();
      if (here >= 0 && h.format != PlyFormat::kAscii && e.fixed_size()) {
        in.seekg(0, std::ios::end);
        const auto end = in.tellg();
        in.seekg(here);
        const auto left = static_cast<std::uint64_t>(end - here);
        if (e.record_size() > 0 && e.count > left / e.record_size())
          ThrowBadInput(name, "byte " + std::to_string(offset),
                        "header promises " + std::to_string(e.count) + " vertices of " + std::to_string(e.record_size()) +
                            " bytes but only " + std::to_string(left) + " bytes follow");
      } else if (e.count > (1ull << 32)) {
        ThrowBadInput(name, "header", "implausible vertex count " + std::to_string(e.count));
      }
      VertexDecoder dec(e, cloud, name);
      if (h.format == PlyFormat::kAscii) ReadAsciiElement(lines, e, &dec);
      else ReadBinaryVertices(in, e, dec, swap, name, offset);
      found = true;
      continue;
    }
    if (found) break;  // nothing after the vertices is needed
    if (h.format == PlyFormat::kAscii) ReadAsciiElement(lines, e, nullptr);
    else SkipBinaryElement(in, e, swap, name, offset);
  }
  if (!found) ThrowBadInput(name, "header", "PLY file has no vertex element");
  CheckFinite(cloud, name);
  return cloud;
}

PointCloud ReadPly(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  return ReadPly(in, path.string());
}

}  // namespace metricsfm
