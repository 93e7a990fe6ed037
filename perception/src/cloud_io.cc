// PCD and PLY files through PCL's readers and writers (pcl::PCLPointCloud2, so any field
// layout and encoding PCL knows). The other translation unit with PCL headers besides
// pcl_steps.cc; only the non-template PCLPointCloud2 entry points are used.

#include <pcl/PCLPointCloud2.h>
#include <pcl/PCLPointField.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <limits>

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
  std::ifstream in(path, std::ios::binary);
  FG_THROW_UNLESS(in.good(), "cannot open ", kind, " file '", path, "'");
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
}

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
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
  } catch (const std::exception& e) {
    throw InputError("cannot read PCD file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot read PCD file '", path, "': not a valid PCD header");
  FG_THROW_UNLESS(!header.fields.empty() && header.point_step > 0, "cannot read PCD file '", path,
                  "': its header declares no fields");
  FG_THROW_UNLESS(FindField(header, "x") && FindField(header, "y") && FindField(header, "z"),
                  "point cloud file '", path, "' has no x, y and z fields");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto file_size = static_cast<unsigned long long>(in.tellg());
  const unsigned long long body =
      static_cast<unsigned long long>(header.width) * header.height * header.point_step;
  if (data_type == 1) {
    FG_THROW_UNLESS(data_idx + body <= file_size, "cannot read PCD file '", path,
                    "': truncated, the binary body needs ", body, " bytes after byte ", data_idx,
                    " of ", file_size);
  } else if (data_type == 2) {
    // binary_compressed: two uint32 (compressed and uncompressed size), then the payload.
    FG_THROW_UNLESS(data_idx + 8 <= file_size, "cannot read PCD file '", path,
                    "': truncated compressed body");
    std::uint32_t sizes[2] = {0, 0};
    in.seekg(data_idx);
    in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    FG_THROW_UNLESS(in.good() && data_idx + 8ull + sizes[0] <= file_size && sizes[1] == body,
                    "cannot read PCD file '", path, "': corrupt compressed body (", sizes[0],
                    " bytes compressed, ", sizes[1], " uncompressed, ", body, " expected)");
  }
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
  } catch (const std::exception& e) {
    throw InputError("cannot read PCD file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot read PCD file '", path, "': not a valid PCD file (PCL error ",
                  rc, ")");
  return FromPcl(cloud, path);
}

PointCloud LoadPly(const std::string& path) {
  CheckReadable(path, "PLY");
  pcl::PCLPointCloud2 cloud;
  pcl::PLYReader reader;
  int rc = -1;
  try {
    rc = reader.read(path, cloud);
  } catch (const std::exception& e) {
    throw InputError("cannot read PLY file '" + path + "': " + e.what());
  }
  FG_THROW_UNLESS(rc >= 0, "cannot read PLY file '", path, "': not a valid PLY file (PCL error ",
                  rc, ")");
  return FromPcl(cloud, path);
}

PointCloud LoadPointCloud(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : Lowercase(path.substr(dot));
  if (ext == ".pcd") return LoadPcd(path);
  if (ext == ".ply") return LoadPly(path);
  throw InputError("point cloud file '" + path + "' has extension '" + ext +
                   "'; known: .pcd, .ply");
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
