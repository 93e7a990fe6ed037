// PCD and PLY files through PCL's readers and writers (pcl::PCLPointCloud2, so any field
// layout and encoding PCL knows). The other translation unit with PCL headers besides
// pcl_steps.cc; only the non-template PCLPointCloud2 entry points are used.

#include <pcl/PCLPointCloud2.h>
#include <pcl/PCLPointField.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <sstream>
#include <vector>

#include "fg/models/error.h"
#include "fg/perception/point_cloud.h"

namespace fg::perception {
namespace {

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const pcl::PCLPointField& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Bytes of one value of a PCLPointField datatype; 0 for none.
int FieldSize(int datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// Reads coordinate field `f` of point `i` as a float (float32 or float64 fields).
float ReadCoordinate(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& f, size_t i) {
  const std::uint8_t* p = cloud.data.data() + i * cloud.point_step + f.offset;
  if (f.datatype == pcl::PCLPointField::FLOAT32) {
    float v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  double v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<float>(v);
}

PointCloud FromPcl(const pcl::PCLPointCloud2& cloud, const std::string& path) {
  const pcl::PCLPointField* fx = FindField(cloud, "x");
  const pcl::PCLPointField* fy = FindField(cloud, "y");
  const pcl::PCLPointField* fz = FindField(cloud, "z");
  FG_THROW_UNLESS(fx && fy && fz, "point cloud file '", path, "' has no x, y and z fields (it has ",
                  cloud.fields.size(), " fields)");
  for (const pcl::PCLPointField* f : {fx, fy, fz}) {
    FG_THROW_UNLESS(
        f->datatype == pcl::PCLPointField::FLOAT32 || f->datatype == pcl::PCLPointField::FLOAT64,
        "point cloud file '", path, "': field ", f->name,
        " is not a float32 or float64 field (datatype ", int{f->datatype}, ")");
  }
  const pcl::PCLPointField* fc = FindField(cloud, "rgba");
  if (!fc) fc = FindField(cloud, "rgb");
  if (fc &&
      !(fc->datatype == pcl::PCLPointField::FLOAT32 || fc->datatype == pcl::PCLPointField::UINT32 ||
        fc->datatype == pcl::PCLPointField::INT32)) {
    fc = nullptr;  // an unknown colour encoding: ignore the colour, keep the points
  }
  const size_t n = static_cast<size_t>(cloud.width) * cloud.height;
  FG_THROW_UNLESS(cloud.data.size() >= n * cloud.point_step, "point cloud file '", path,
                  "' is truncated: ", cloud.data.size(), " bytes for ", n, " points of ",
                  cloud.point_step, " bytes");
  for (const pcl::PCLPointField* f : {fx, fy, fz, fc}) {
    if (!f) continue;
    const size_t size = f->datatype == pcl::PCLPointField::FLOAT64 ? 8 : 4;
    FG_THROW_UNLESS(f->offset + size <= cloud.point_step, "point cloud file '", path, "': field ",
                    f->name, " lies outside the point (offset ", f->offset, ", point size ",
                    cloud.point_step, ")");
  }

  PointCloud out;
  out.width = static_cast<int>(cloud.width);
  out.height = static_cast<int>(cloud.height);
  if (n == 0) {
    out.width = 0;
    out.height = 0;
  }
  out.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out.points[i] = Eigen::Vector3f(ReadCoordinate(cloud, *fx, i), ReadCoordinate(cloud, *fy, i),
                                    ReadCoordinate(cloud, *fz, i));
  }
  if (fc) {
    out.colors.resize(n);
    for (size_t i = 0; i < n; ++i) {
      std::uint32_t packed;  // 0xAARRGGBB, whether stored as float or as integer
      std::memcpy(&packed, cloud.data.data() + i * cloud.point_step + fc->offset, sizeof packed);
      out.colors[i] = {static_cast<std::uint8_t>((packed >> 16) & 0xff),
                       static_cast<std::uint8_t>((packed >> 8) & 0xff),
                       static_cast<std::uint8_t>(packed & 0xff)};
    }
  }
  return out;
}

void CheckReadable(const std::string& path, const char* kind) {
  // A directory opens as a stream too (and PCL's header reader then never ends), a FIFO blocks.
  const std::string why = UnreadableFileReason(path);
  FG_THROW_UNLESS(why.empty(), "cannot read ", kind, " file '", path, "': ", why);
}

pcl::PCLPointCloud2 ToPcl(const PointCloud& cloud) {
  pcl::PCLPointCloud2 out;
  out.width = static_cast<std::uint32_t>(cloud.width);
  out.height = static_cast<std::uint32_t>(cloud.height);
  if (cloud.empty()) {
    out.width = 0;
    out.height = 1;
  }
  const char* names[] = {"x", "y", "z", "rgb"};
  const int num_fields = cloud.has_colors() ? 4 : 3;
  for (int k = 0; k < num_fields; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = pcl::PCLPointField::FLOAT32;  // PCL's convention for packed rgb too
    f.count = 1;
    out.fields.push_back(f);
  }
  out.point_step = static_cast<std::uint32_t>(4 * num_fields);
  out.row_step = out.point_step * out.width;
  out.is_bigendian = false;
  bool dense = true;
  out.data.resize(static_cast<size_t>(out.point_step) * cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    std::uint8_t* p = out.data.data() + i * out.point_step;
    std::memcpy(p, cloud.points[i].data(), 12);
    dense = dense && cloud.points[i].allFinite();
    if (cloud.has_colors()) {
      const auto& c = cloud.colors[i];
      const std::uint32_t packed = 0xff000000u | (std::uint32_t{c[0]} << 16) |
                                   (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
      std::memcpy(p + 12, &packed, 4);
    }
  }
  out.is_dense = dense;
  return out;
}

void CheckSavable(const PointCloud& cloud, const std::string& path) {
  std::string why;
  FG_THROW_UNLESS(cloud.IsValid(&why), "cannot save '", path, "': ", why);
  // Where the file cannot go, said (PCL's writers answer only "error -1").
  std::error_code ec;
  FG_THROW_UNLESS(!std::filesystem::is_directory(path, ec), "cannot save '", path, "': it is a directory");
  const std::filesystem::path parent = std::filesystem::absolute(path, ec).parent_path();
  FG_THROW_UNLESS(std::filesystem::is_directory(parent, ec), "cannot save '", path, "': its directory ", parent.string(),
                  " does not exist");
}

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The file name's extension from its last dot, lowercase ("" without one).
std::string Extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lowercase(path.substr(dot));
}

// Checks the header (and, for binary bodies, the file's size) before PCL reads the body:
// PCL 1.13's reader crashes on some malformed files (e.g. a header without fields).
void CheckPcdHeader(const std::string& path) {
  pcl::PCLPointCloud2 header;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  int rc = -1;
  try {
    rc = reader.readHeader(path, header, origin, orientation, version, data_type, data_idx);
  } catch (const std::bad_alloc&) {
    throw InputError("cannot read PCD file '" + path +
                     "': its header declares more data than fits in memory (COUNT, WIDTH, HEIGHT or POINTS)");
  } catch (const std::length_error&) {
    throw InputError("cannot read PCD file '" + path +
                     "': its header declares an impossible size (a negative COUNT, WIDTH, HEIGHT or POINTS)");
  } catch (const std::exception& e) {
    throw InputError("cannot read PCD file '" + path + "': " + e.what());
  }
  if (rc < 0) {
    // PCL tells why on stderr only; the common case named here: the point count is not the
    // cloud's width × height.
    std::ifstream head(path, std::ios::binary);
    std::string line;
    long long width = -1, height = -1, points = -1;
    for (int n = 0; n < 64 && std::getline(head, line); ++n) {
      std::istringstream words(line);
      std::string key;
      long long value = -1;
      words >> key >> value;
      if (key == "WIDTH") width = value;
      if (key == "HEIGHT") height = value;
      if (key == "POINTS") points = value;
      if (key == "DATA") break;
    }
    FG_THROW_UNLESS(!(width > 0 && height > 0 && points >= 0 && width * height != points), "cannot read PCD file '",
                    path, "': its header's POINTS ", points, " is not WIDTH × HEIGHT = ", width, " × ", height);
    throw InputError("cannot read PCD file '" + path + "': not a valid PCD header");
  }
  FG_THROW_UNLESS(data_idx > 0, "cannot read PCD file '", path, "': its header is truncated (no DATA line)");
  {
    // PCL reads any DATA word it does not know as ascii: a typo is named instead.
    std::ifstream head(path, std::ios::binary);
    std::string header_text(std::min<unsigned int>(data_idx, 1u << 16), '\0');
    head.read(header_text.data(), static_cast<std::streamsize>(header_text.size()));
    const size_t at = header_text.rfind("DATA ");
    if (at != std::string::npos) {
      std::string word = header_text.substr(at + 5, header_text.find_first_of("\r\n", at) - at - 5);
      word.erase(word.find_last_not_of(" \t") + 1);
      for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));  // PCL's case too
      FG_THROW_UNLESS(word == "ascii" || word == "binary" || word == "binary_compressed", "cannot read PCD file '", path,
                      "': DATA '", word.substr(0, 32), "' is none of ascii, binary, binary_compressed");
    }
  }
  FG_THROW_UNLESS(!header.fields.empty() && header.point_step > 0, "cannot read PCD file '", path,
                  "': its header declares no fields");
  // Each field a known type (SIZE and TYPE agree), COUNT ≥ 1, inside the point: a negative or
  // odd SIZE makes PCL's reader run off its buffers.
  unsigned long long step = 0;
  for (const pcl::PCLPointField& f : header.fields) {
    const int size = FieldSize(f.datatype);
    FG_THROW_UNLESS(size > 0, "cannot read PCD file '", path, "': field '", f.name,
                    "' has no valid SIZE and TYPE (1, 2, 4 or 8 bytes; I, U or F)");
    FG_THROW_UNLESS(f.count >= 1, "cannot read PCD file '", path, "': field '", f.name,
                    "' has COUNT ", f.count, " (≥ 1 needed)");
    FG_THROW_UNLESS(f.offset == step, "cannot read PCD file '", path, "': field '", f.name,
                    "' is not where SIZE and COUNT of the fields before it put it");
    step += static_cast<unsigned long long>(size) * f.count;
  }
  FG_THROW_UNLESS(step == header.point_step, "cannot read PCD file '", path, "': its fields take ", step,
                  " bytes, the header's point size is ", header.point_step);
  FG_THROW_UNLESS(FindField(header, "x") && FindField(header, "y") && FindField(header, "z"),
                  "point cloud file '", path, "' has no x, y and z fields");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto file_size = static_cast<unsigned long long>(in.tellg());
  const unsigned long long points = static_cast<unsigned long long>(header.width) * header.height;
  FG_THROW_UNLESS(points <= std::numeric_limits<unsigned long long>::max() / header.point_step,
                  "cannot read PCD file '", path, "': its header declares an impossible size (", header.width,
                  " × ", header.height, " points of ", header.point_step, " bytes)");
  const unsigned long long body = points * header.point_step;
  if (data_type == 0) {
    // ASCII: a point takes at least one character per value and a separator.
    unsigned long long values = 0;
    for (const pcl::PCLPointField& f : header.fields) values += f.count;
    FG_THROW_UNLESS(data_idx + points * 2 * values <= file_size + 1, "cannot read PCD file '",
                    path, "': truncated, its header declares ", points, " points but the file has ",
                    file_size - std::min<unsigned long long>(data_idx, file_size), " bytes of data");
    // Each point a line of that many numbers (PCL's reader makes 0 of what is not one, and of
    // a line cut short): a line that is not is named.
    in.clear();
    in.seekg(data_idx);
    std::string line;
    unsigned long long read_points = 0;
    for (unsigned long long number = 1; read_points < points && std::getline(in, line); ++number) {
      const char* c = line.c_str();
      unsigned long long found = 0;
      for (;;) {
        while (*c == ' ' || *c == '\t' || *c == '\r') ++c;
        if (*c == '\0') break;
        char* end = nullptr;
        std::strtod(c, &end);
        const bool separated = end != c && (*end == '\0' || *end == ' ' || *end == '\t' || *end == '\r');
        FG_THROW_UNLESS(separated, "cannot read PCD file '", path, "': data line ", number, " has '",
                        std::string(c, std::min<size_t>(std::strcspn(c, " \t\r"), 24)),
                        "' where a number is expected (values are separated by spaces)");
        ++found;
        c = end;
      }
      if (found == 0 && line.empty()) continue;  // an empty line (PCL skips it)
      // (PCL reads a line of blanks as a point at the origin, and a real one is then dropped.)
      FG_THROW_UNLESS(found > 0, "cannot read PCD file '", path, "': data line ", number,
                      " has no values (only blanks)");
      FG_THROW_UNLESS(found == values, "cannot read PCD file '", path, "': data line ", number, " has ", found,
                      " values, the header's fields have ", values);
      ++read_points;
    }
    FG_THROW_UNLESS(read_points == points, "cannot read PCD file '", path, "': truncated, its header declares ",
                    points, " points, the data has ", read_points);
  } else if (data_type == 1) {
    FG_THROW_UNLESS(data_idx + body <= file_size, "cannot read PCD file '", path,
                    "': truncated, the binary body needs ", body, " bytes after byte ", data_idx,
                    " of ", file_size);
  } else if (data_type == 2) {
    // binary_compressed: two uint32 (compressed and uncompressed size), then the payload.
    FG_THROW_UNLESS(data_idx + 8 <= file_size, "cannot read PCD file '", path,
                    "': truncated, no compressed body after the header");
    std::uint32_t sizes[2] = {0, 0};
    in.seekg(data_idx);
    in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    FG_THROW_UNLESS(in.good(), "cannot read PCD file '", path, "': truncated compressed body");
    FG_THROW_UNLESS(data_idx + 8ull + sizes[0] <= file_size, "cannot read PCD file '", path,
                    "': truncated, the compressed body needs ", sizes[0], " bytes after byte ", data_idx + 8,
                    " of ", file_size);
    FG_THROW_UNLESS(sizes[1] == body, "cannot read PCD file '", path, "': corrupt compressed body (",
                    sizes[1], " bytes uncompressed, ", body, " for the ", points, " points the header declares)");
    // LZF expands a byte to at most ~90: a body far beyond that is a corrupt header.
    FG_THROW_UNLESS(body <= 100ull * sizes[0] + 1024, "cannot read PCD file '", path, "': its header declares ",
                    points, " points (", body, " bytes) for a compressed body of ", sizes[0], " bytes");
  }
}

// The PLY header read here before PCL reads the file: the format, each element's count and
// properties, and the smallest body they need, against the file's size (a count far beyond
// the file made PCL's reader allocate for it: 14 GB for a declared 10¹¹ points). Returns the
// vertex count.
unsigned long long CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto file_size = static_cast<unsigned long long>(in.tellg());
  in.seekg(0);
  auto fail = [&](const std::string& why) -> InputError {
    return InputError("cannot read PLY file '" + path + "': " + why);
  };
  auto type_size = [](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    unsigned long long min_bytes = 0;  // per item, binary: scalars plus each list's count field
    int properties = 0;
    std::vector<bool> lists;  // per property in order: a list (a count, then that many values)
    bool x = false, y = false, z = false;
  };
  std::vector<Element> elements;
  std::string line, format;
  bool ended = false;
  std::optional<unsigned long long> num_cols, num_rows;  // obj_info, an organized cloud's
  for (int n = 0; !ended && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 0) {
      if (line != "ply") throw fail("it does not start with 'ply'");
      continue;
    }
    if (static_cast<unsigned long long>(in.tellg()) > 65536 || n > 10000) break;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      words >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        throw fail("unknown format '" + format + "'");
      }
    } else if (key == "element") {
      Element e;
      std::string count;
      words >> e.name >> count;
      if (count.empty() || count.size() > 15 || !std::all_of(count.begin(), count.end(), [](unsigned char c) { return std::isdigit(c); })) {
        throw fail("element '" + e.name + "' has count '" + count + "' (a whole number, at most 15 digits)");
      }
      e.count = std::stoull(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw fail("a property before any element");
      Element& e = elements.back();
      std::string type, name;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> name;
        // PCL sizes a vertex by its first vertex's lists: another length moves the coordinates
        // of the rest (or writes past the cloud, an abort).
        if (e.name == "vertex") throw fail("its vertices have a list property '" + name + "' (not read)");
        if (type_size(count_type) == 0 || type_size(item_type) == 0) {
          throw fail("property list '" + name + "' of element '" + e.name + "' has unknown types '" + count_type +
                     "' / '" + item_type + "'");
        }
        e.min_bytes += static_cast<unsigned long long>(type_size(count_type));
        e.lists.push_back(true);
      } else {
        words >> name;
        if (type_size(type) == 0) throw fail("property '" + name + "' of element '" + e.name + "' has unknown type '" + type + "'");
        e.min_bytes += static_cast<unsigned long long>(type_size(type));
        e.lists.push_back(false);
        e.x |= name == "x";
        e.y |= name == "y";
        e.z |= name == "z";
      }
      ++e.properties;
    } else if (key == "end_header") {
      ended = true;
    } else if (key == "obj_info") {
      // PCL takes num_cols × num_rows as the cloud's width × height and sizes it so.
      std::string what, value;
      words >> what >> value;
      if (what == "num_cols" || what == "num_rows") {
        if (value.empty() || value.size() > 9 || !std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c); })) {
          throw fail("obj_info " + what + " is '" + value + "' (a whole number, at most 9 digits)");
        }
        (what == "num_cols" ? num_cols : num_rows) = std::stoull(value);
      }
    } else if (key != "comment" && !key.empty()) {
      throw fail("unknown header line '" + line.substr(0, 60) + "'");
    }
  }
  if (!ended) throw fail("no 'end_header' in its first 64 KiB");
  if (format.empty()) throw fail("no 'format' line");
  const auto header_bytes = static_cast<unsigned long long>(in.tellg());
  const unsigned long long data = file_size >= header_bytes ? file_size - header_bytes : 0;
  const Element* vertex = nullptr;
  long double needed = 0.0L;
  for (const Element& e : elements) {
    if (e.name == "vertex") vertex = &e;
    // ASCII: an item takes at least one character and a separator per property.
    const unsigned long long per_item = format == "ascii" ? 2ull * static_cast<unsigned long long>(std::max(1, e.properties))
                                                          : std::max<unsigned long long>(1, e.min_bytes);
    needed += static_cast<long double>(e.count) * per_item;
  }
  if (vertex == nullptr) throw fail("no 'element vertex'");
  if (!(vertex->x && vertex->y && vertex->z)) throw fail("its vertices have no x, y and z properties");
  if ((num_cols || num_rows) && (!num_cols || !num_rows || *num_cols * *num_rows != vertex->count)) {
    throw fail("its obj_info num_cols " + (num_cols ? std::to_string(*num_cols) : std::string("(none)")) +
               " × num_rows " + (num_rows ? std::to_string(*num_rows) : std::string("(none)")) + " is not its " +
               std::to_string(vertex->count) + " vertices");
  }
  if (needed > static_cast<long double>(data) + 1.0L) {
    throw fail("truncated or corrupt: its header declares " + std::to_string(vertex->count) + " vertices" +
               (elements.size() > 1 ? " and more elements" : "") + ", at least " +
               std::to_string(static_cast<unsigned long long>(needed)) + " bytes, but " + std::to_string(data) +
               " bytes follow the header");
  }
  if (format == "ascii") {
    // Each item a line of its properties' numbers (PCL's reader makes NaN of what is not one,
    // and the cloud would lose those points quietly; it refuses an empty line with no word of
    // where): a line that is not is named.
    in.clear();
    in.seekg(static_cast<std::streamoff>(header_bytes));
    unsigned long long number = 0;  // the body's line
    for (const Element& e : elements) {
      for (unsigned long long item = 0; item < e.count; ++item) {
        if (!std::getline(in, line)) {
          throw fail("truncated: the body ends after " + std::to_string(item) + " of the " + std::to_string(e.count) +
                     " '" + e.name + "' items its header declares");
        }
        ++number;
        const char* c = line.c_str();
        auto next_number = [&](double* value) {
          while (*c == ' ' || *c == '\t' || *c == '\r') ++c;
          if (*c == '\0') return false;
          char* end = nullptr;
          *value = std::strtod(c, &end);
          if (end == c || !(*end == '\0' || *end == ' ' || *end == '\t' || *end == '\r')) {
            throw fail("body line " + std::to_string(number) + " ('" + e.name + "' " + std::to_string(item) + ") has '" +
                       std::string(c, std::min<size_t>(std::strcspn(c, " \t\r"), 24)) + "' where a number is expected");
          }
          c = end;
          return true;
        };
        auto short_line = [&](const std::string& what) {
          return fail("body line " + std::to_string(number) + " ('" + e.name + "' " + std::to_string(item) + ") " + what);
        };
        double v = 0.0;
        for (size_t k = 0; k < e.lists.size(); ++k) {
          if (!next_number(&v)) throw short_line("has fewer values than the header's " + std::to_string(e.properties) + " properties");
          if (!e.lists[k]) continue;
          if (!(v >= 0.0 && v <= 1e6 && v == std::floor(v))) throw short_line("has list count '" + std::to_string(v) + "'");
          for (long n = static_cast<long>(v); n > 0; --n) {
            if (!next_number(&v)) throw short_line("ends inside a list");
          }
        }
        if (next_number(&v)) throw short_line("has more values than the header's " + std::to_string(e.properties) + " properties");
      }
    }
  }
  return vertex->count;
}

}  // namespace

PointCloud LoadPcd(const std::string& path) {
  CheckReadable(path, "PCD");
  CheckPcdHeader(path);
  pcl::PCLPointCloud2 cloud;
  pcl::PCDReader reader;
  int rc = -1;
  try {
    rc = reader.read(path, cloud);
  } catch (const std::bad_alloc&) {
    throw InputError("cannot read PCD file '" + path + "': it declares more data than fits in memory");
  } catch (const std::exception& e) {
    throw InputError("cannot read PCD file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot read PCD file '", path, "': not a valid PCD file (PCL error ",
                  rc, ")");
  return FromPcl(cloud, path);
}

PointCloud LoadPly(const std::string& path) {
  CheckReadable(path, "PLY");
  const unsigned long long vertices = CheckPlyHeader(path);
  if (vertices == 0) return PointCloud{};  // a PLY of no vertices: the empty cloud
  pcl::PCLPointCloud2 cloud;
  pcl::PLYReader reader;
  int rc = -1;
  try {
    rc = reader.read(path, cloud);
  } catch (const std::bad_alloc&) {
    throw InputError("cannot read PLY file '" + path + "': it declares more data than fits in memory");
  } catch (const std::exception& e) {
    throw InputError("cannot read PLY file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot read PLY file '", path, "': not a valid PLY file (PCL error ",
                  rc, ")");
  const unsigned long long read = static_cast<unsigned long long>(cloud.width) * cloud.height;
  FG_THROW_UNLESS(read == vertices, "cannot read PLY file '", path, "': PCL read ", read,
                  " points where its header declares ", vertices, " (a corrupt body)");
  return FromPcl(cloud, path);
}

PointCloud LoadPointCloud(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == ".pcd") return LoadPcd(path);
  if (ext == ".ply") return LoadPly(path);
  throw InputError("point cloud file '" + path + "' has extension '" + ext +
                   "'; known: .pcd, .ply");
}

void SavePointCloud(const std::string& path, const PointCloud& cloud) {
  const std::string ext = Extension(path);
  FG_THROW_UNLESS(ext == ".pcd" || ext == ".ply", "cannot save point cloud file '", path, "': extension '", ext,
                  "'; known: .pcd, .ply");
  if (ext == ".pcd") {
    SavePcd(path, cloud);
  } else {
    SavePly(path, cloud);
  }
}

void SavePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  CheckSavable(cloud, path);
  const pcl::PCLPointCloud2 out = ToPcl(cloud);
  pcl::PCDWriter writer;
  int rc = -1;
  switch (encoding) {
    case PcdEncoding::kAscii:
      rc = writer.writeASCII(path, out);
      break;
    case PcdEncoding::kBinary:
      rc = writer.writeBinary(path, out);
      break;
    case PcdEncoding::kBinaryCompressed:
      rc = writer.writeBinaryCompressed(path, out);
      break;
  }
  FG_THROW_UNLESS(rc >= 0, "cannot write PCD file '", path, "' (PCL error ", rc, ")");
}

void SavePly(const std::string& path, const PointCloud& cloud, bool ascii) {
  CheckSavable(cloud, path);
  const pcl::PCLPointCloud2 out = ToPcl(cloud);
  pcl::PLYWriter writer;
  int rc = -1;
  try {
    rc = ascii ? writer.writeASCII(path, out) : writer.writeBinary(path, out);
  } catch (const std::exception& e) {
    throw InputError("cannot write PLY file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot write PLY file '", path, "' (PCL error ", rc, ")");
}

}  // namespace fg::perception
