// The point cloud value type, its PCD / PLY loaders and writers, the sensor transform.

#include "fg/perception/point_cloud.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "fg_pc_" + name; }

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

PointCloud RandomOrganized(int width, int height, bool colors, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::uniform_int_distribution<int> c(0, 255);
  PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  for (int i = 0; i < width * height; ++i) {
    if (i % 7 == 3) {
      cloud.points.push_back(Eigen::Vector3f::Constant(std::nanf("")));  // no return
    } else {
      cloud.points.emplace_back(u(rng), u(rng), u(rng));
    }
    if (colors) {
      cloud.colors.push_back({static_cast<std::uint8_t>(c(rng)), static_cast<std::uint8_t>(c(rng)),
                              static_cast<std::uint8_t>(c(rng))});
    }
  }
  return cloud;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b, float tol = 0.0f) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    if (!a.points[i].allFinite()) {
      EXPECT_FALSE(b.points[i].allFinite()) << i;
      continue;
    }
    EXPECT_LE((a.points[i] - b.points[i]).cwiseAbs().maxCoeff(), tol) << i;
  }
  ASSERT_EQ(a.colors.size(), b.colors.size());
  for (size_t i = 0; i < a.colors.size(); ++i) EXPECT_EQ(a.colors[i], b.colors[i]) << i;
}

TEST(PointCloudTest, LayoutValidity) {
  std::string why;
  EXPECT_TRUE(PointCloud{}.IsValid(&why)) << why;
  PointCloud c = PointCloud::Unorganized({Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()});
  EXPECT_TRUE(c.IsValid(&why)) << why;
  EXPECT_EQ(c.width, 2);
  EXPECT_EQ(c.height, 1);
  EXPECT_FALSE(c.organized());
  c.height = 2;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("2 × 2"), std::string::npos) << why;
  c.height = 1;
  c.colors.resize(1);
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("colours"), std::string::npos) << why;
}

TEST(PointCloudTest, TransformKeepsInvalidPointsAndLayout) {
  PointCloud c = RandomOrganized(4, 3, true, 1);
  const Eigen::Isometry3d X_WS =
      PoseFromXyzRpy(Eigen::Vector3d(0.1, -0.2, 1.3), Eigen::Vector3d(0.3, -0.5, 1.1));
  const PointCloud w = TransformCloud(c, X_WS);
  ASSERT_EQ(w.width, 4);
  ASSERT_EQ(w.height, 3);
  EXPECT_EQ(w.colors, c.colors);
  for (int i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) {
      EXPECT_FALSE(w.points[i].allFinite());
      continue;
    }
    const Eigen::Vector3d expected = X_WS * c.points[i].cast<double>();
    EXPECT_LT((w.points[i].cast<double>() - expected).norm(), 1e-5);
  }
  Eigen::Isometry3d bad = X_WS;
  bad(1, 1) = std::nan("");
  EXPECT_THROW(TransformCloud(c, bad), InputError);
}

TEST(PointCloudTest, RollPitchYawIsUrdfConvention) {
  const Eigen::Isometry3d X =
      PoseFromXyzRpy(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, M_PI / 2));
  EXPECT_LT((X * Eigen::Vector3d::UnitX() - Eigen::Vector3d(1, 3, 3)).norm(), 1e-12);
  // Fixed axes: roll about x first, then pitch about y, then yaw about z.
  const Eigen::Vector3d rpy(0.2, -0.4, 0.9);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((PoseFromXyzRpy(Eigen::Vector3d::Zero(), rpy).linear() - R).norm(), 1e-12);
}

TEST(PointCloudTest, PcdRoundTripInEveryEncoding) {
  const PointCloud cloud = RandomOrganized(16, 9, true, 2);
  for (PcdEncoding e :
       {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    SCOPED_TRACE(static_cast<int>(e));
    const std::string path = TempPath("roundtrip.pcd");
    SavePcd(path, cloud, e);
    // ASCII keeps 8 significant digits.
    ExpectSameCloud(cloud, LoadPcd(path), e == PcdEncoding::kAscii ? 1e-6f : 0.0f);
    ExpectSameCloud(cloud, LoadPointCloud(path), e == PcdEncoding::kAscii ? 1e-6f : 0.0f);
  }
  // Without colours, unorganized.
  PointCloud plain = RandomOrganized(20, 1, false, 3);
  const std::string path = TempPath("plain.pcd");
  SavePcd(path, plain);
  const PointCloud back = LoadPcd(path);
  EXPECT_FALSE(back.has_colors());
  ExpectSameCloud(plain, back);
}

TEST(PointCloudTest, PlyRoundTripAsciiAndBinary) {
  // Unorganized with colours, and organized (PCL keeps the layout in the camera element).
  for (const PointCloud& cloud :
       {RandomOrganized(50, 1, true, 4), RandomOrganized(8, 6, false, 7)}) {
    for (bool ascii : {true, false}) {
      SCOPED_TRACE(ascii ? "ascii" : "binary");
      const std::string path = TempPath(ascii ? "a.ply" : "b.ply");
      SavePly(path, cloud, ascii);
      const PointCloud back = LoadPly(path);
      EXPECT_EQ(back.organized(), cloud.organized());
      ExpectSameCloud(cloud, back, ascii ? 1e-6f : 0.0f);
    }
  }
}

TEST(PointCloudTest, HandWrittenAsciiPcdXyz) {
  const std::string path = TempPath("hand.pcd");
  WriteFile(path,
            "# .PCD v0.7 - Point Cloud Data file format\n"
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
            "0.1 0.2 1.5\nnan nan nan\n-0.3 0.25 2\n1 2 3\n");
  const PointCloud c = LoadPcd(path);
  EXPECT_EQ(c.width, 2);
  EXPECT_EQ(c.height, 2);
  EXPECT_TRUE(c.organized());
  EXPECT_FALSE(c.has_colors());
  EXPECT_EQ(CountFinite(c), 3);
  EXPECT_FLOAT_EQ(c.points[2].y(), 0.25f);
  EXPECT_FALSE(c.points[1].allFinite());
}

TEST(PointCloudTest, HandWrittenPcdWithDoublesAndPackedRgb) {
  // rgb as the usual packed float: 0x00ff8040 → r 255, g 128, b 64.
  const std::uint32_t packed = 0x00ff8040u;
  float as_float;
  std::memcpy(&as_float, &packed, 4);
  char rgb[64];
  std::snprintf(rgb, sizeof rgb, "%.9g", static_cast<double>(as_float));
  const std::string path = TempPath("double.pcd");
  WriteFile(path, std::string("VERSION 0.7\nFIELDS x y z rgb\nSIZE 8 8 8 4\nTYPE F F F F\n"
                              "COUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n"
                              "0.5 -0.25 1.75 ") +
                      rgb + "\n");
  const PointCloud c = LoadPcd(path);
  ASSERT_EQ(c.size(), 1);
  EXPECT_FLOAT_EQ(c.points[0].x(), 0.5f);
  EXPECT_FLOAT_EQ(c.points[0].z(), 1.75f);
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors[0], (std::array<std::uint8_t, 3>{255, 128, 64}));
}

TEST(PointCloudTest, HandWrittenPlyWithColours) {
  const std::string path = TempPath("hand.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 3\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
            "0 0 1 255 0 0\n0.5 0 1 0 255 0\n0 0.5 1.25 10 20 30\n");
  const PointCloud c = LoadPly(path);
  ASSERT_EQ(c.size(), 3);
  EXPECT_FALSE(c.organized());
  EXPECT_FLOAT_EQ(c.points[2].z(), 1.25f);
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors[0], (std::array<std::uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(c.colors[2], (std::array<std::uint8_t, 3>{10, 20, 30}));
}

// Each bad file is an InputError that names the file (and says `what`, if given).
void ExpectInputErrorNaming(const std::string& path, const std::string& what = "") {
  try {
    LoadPointCloud(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

// Writes `text` to the temporary file `name`: loading it is an InputError naming it and `what`.
void ExpectTextRefused(const std::string& name, const std::string& text, const std::string& what) {
  const std::string path = TempPath(name);
  WriteFile(path, text);
  ExpectInputErrorNaming(path, what);
}

TEST(PointCloudTest, MissingFileIsAnInputErrorNamingIt) {
  ExpectInputErrorNaming(TempPath("does_not_exist.pcd"));
  ExpectInputErrorNaming(TempPath("does_not_exist.ply"));
}

// A directory named like a cloud (PCL's header reader never ended on it), and ASCII data lines
// that are not numbers, or not as many as the fields (PCL made 0 of them): refused, naming why.
TEST(PointCloudTest, DirectoriesAndBadAsciiLinesAreInputErrorsNamingThem) {
  const std::string dir = TempPath("a_directory.pcd");
  std::filesystem::create_directories(dir);
  ExpectInputErrorNaming(dir, "a directory");
  std::filesystem::remove(dir);
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";
  ExpectTextRefused("commas.pcd", header + "0.1 0.2 0.3\n0.4,0.5,0.6\n0.7 0.8 0.9\n",
                    "data line 2 has '0.4,0.5,0.6'");
  ExpectTextRefused("cut_line.pcd", header + "0.1 0.2 0.3\n0.4 0.5 0.6\n0.7 0.8", "data line 3 has 2 values");
  const std::string fine = TempPath("fine_ascii.pcd");
  WriteFile(fine, header + "0.1 0.2 0.3\n\n0.4 0.5 nan\n0.7 0.8 0.9\n");
  const PointCloud loaded = LoadPointCloud(fine);
  EXPECT_EQ(loaded.points.size(), 3u);
}

// ASCII PLY lines that are not numbers, or not as many as the properties (PCL's reader made
// NaN of them, and the points were lost without a word), and a FIFO named like a cloud (its
// reader would wait for a writer): refused, naming why. A list property (faces) is counted.
TEST(PointCloudTest, BadAsciiPlyLinesAndFifosAreInputErrorsNamingThem) {
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\n";
  ExpectTextRefused("garbage_token.ply", header + "end_header\n0.1 0.2 0.3\n0.4abc 0.5 0.6\n0.7 0.8 0.9\n",
                    "body line 2 ('vertex' 1) has '0.4abc' where a number is expected");
  ExpectTextRefused("few_values.ply", header + "end_header\n0.1 0.2 0.3\n0.4 0.5\n0.7 0.8 0.9\n",
                    "body line 2 ('vertex' 1) has fewer values");
  ExpectTextRefused("many_values.ply", header + "end_header\n0.1 0.2 0.3 0.4\n0.4 0.5 0.6\n0.7 0.8 0.9\n",
                    "body line 1 ('vertex' 0) has more values");
  const std::string faces = header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                     "0.1 0.2 0.3\n0.4 0.5 nan\n0.7 0.8 0.9\n";
  const std::string fine = TempPath("fine_faces.ply");
  WriteFile(fine, faces + "3 0 1 2\n");
  EXPECT_EQ(LoadPointCloud(fine).points.size(), 3u);
  ExpectTextRefused("cut_list.ply", faces + "3 0 1\n", "ends inside a list");
  ExpectTextRefused("no_faces.ply", faces, "0 of the 1 'face' items");
  ExpectTextRefused("empty_line.ply", header + "end_header\n0.1 0.2 0.3\n\n0.4 0.5 0.6\n0.7 0.8 0.9\n",
                    "body line 2 ('vertex' 1) has fewer values");
  const std::string fifo = TempPath("a_fifo.ply");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  ExpectInputErrorNaming(fifo, "not a regular file");
  std::filesystem::remove(fifo);
  // Nor can a cloud be saved where no file can go (PCL said only "error -1").
  const PointCloud cloud = LoadPointCloud(fine);
  std::filesystem::create_directories(TempPath("dir.pcd"));
  for (const auto& [path, why] : {std::pair{TempPath("dir.pcd"), std::string("it is a directory")},
                                  std::pair{std::string("/nonexistent/dir/c.pcd"), std::string("does not exist")}}) {
    try {
      SavePointCloud(path, cloud);
      ADD_FAILURE() << "saved to " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(TempPath("dir.pcd"));
}

TEST(PointCloudTest, CorruptFilesAreInputErrorsNamingThem) {
  const std::string garbage = TempPath("garbage.pcd");
  WriteFile(garbage, "this is not a point cloud\n\x01\x02\x03");
  ExpectInputErrorNaming(garbage);

  const std::string garbage_ply = TempPath("garbage.ply");
  WriteFile(garbage_ply,
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n");
  ExpectInputErrorNaming(garbage_ply);

  // A binary PCD cut short.
  const std::string cut = TempPath("truncated.pcd");
  SavePcd(cut, RandomOrganized(64, 48, false, 5), PcdEncoding::kBinary);
  std::string bytes;
  {
    std::ifstream in(cut, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  WriteFile(cut, bytes.substr(0, bytes.size() / 2));
  ExpectInputErrorNaming(cut);

  // A compressed PCD with its payload damaged.
  const std::string damaged = TempPath("damaged.pcd");
  SavePcd(damaged, RandomOrganized(64, 48, true, 6), PcdEncoding::kBinaryCompressed);
  {
    std::ifstream in(damaged, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t body = bytes.find("DATA binary_compressed\n") + 23;
  for (size_t i = body; i < body + 8 && i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xff);
  WriteFile(damaged, bytes);
  ExpectInputErrorNaming(damaged);

  // A binary PLY cut short, and one whose header lies about its vertex count.
  const std::string cut_ply = TempPath("truncated.ply");
  SavePly(cut_ply, RandomOrganized(64, 48, true, 8), /*ascii=*/false);
  {
    std::ifstream in(cut_ply, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  WriteFile(cut_ply, bytes.substr(0, bytes.size() / 2));
  ExpectInputErrorNaming(cut_ply);
  const std::string lying_ply = TempPath("lying.ply");
  WriteFile(lying_ply,
            "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n"
            "\x01\x02\x03\x04");
  ExpectInputErrorNaming(lying_ply);

  // No x, y, z fields.
  const std::string no_xyz = TempPath("no_xyz.pcd");
  WriteFile(no_xyz,
            "VERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
            "POINTS 1\nDATA ascii\n0.5\n");
  ExpectInputErrorNaming(no_xyz);

  // Unknown extension.
  const std::string txt = TempPath("cloud.xyz");
  WriteFile(txt, "0 0 0\n");
  ExpectInputErrorNaming(txt);
}

// Headers that lie: what made PCL's readers crash (a negative SIZE), allocate for counts far
// beyond the file (a PLY of 10¹¹ vertices: 14 GB and a minute), or report garbage counts are
// refused from the header, naming what is wrong.
TEST(PointCloudTest, LyingHeadersAreRefusedBeforeTheBodyIsRead) {
  const std::string header = "VERSION 0.7\nFIELDS x y z\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nPOINTS 4\n";
  const std::string negative_size = TempPath("negative_size.pcd");
  WriteFile(negative_size, "VERSION 0.7\nFIELDS x y z\nSIZE -4 4 4\n" + header.substr(header.find("TYPE")) +
                               "DATA ascii\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  ExpectInputErrorNaming(negative_size, "SIZE");
  const std::string negative_points = TempPath("negative_points.pcd");
  WriteFile(negative_points, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH -1\nHEIGHT 1\n"
                                 "POINTS -1\nDATA ascii\n0 0 0\n");
  ExpectInputErrorNaming(negative_points);
  const std::string many_ascii = TempPath("many_ascii.pcd");
  WriteFile(many_ascii, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 500\nHEIGHT 1\n"
                            "POINTS 500\nDATA ascii\n0 0 0\n1 1 1\n");
  ExpectInputErrorNaming(many_ascii, "declares 500 points");
  const std::string no_data = TempPath("no_data.pcd");
  WriteFile(no_data, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n");
  ExpectInputErrorNaming(no_data, "no DATA line");

  const std::string huge_ply = TempPath("huge_count.ply");
  WriteFile(huge_ply, "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\n"
                      "property float x\nproperty float y\nproperty float z\nend_header\n" + std::string(120, '\0'));
  ExpectInputErrorNaming(huge_ply, "declares 99999999999 vertices");
  const std::string negative_ply = TempPath("negative_count.ply");
  WriteFile(negative_ply, "ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n");
  ExpectInputErrorNaming(negative_ply, "count '-1'");
  const std::string faces_ply = TempPath("missing_faces.ply");
  WriteFile(faces_ply, "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1000000\nproperty list uchar int vertex_indices\nend_header\n" +
                           std::string(12, '\0'));
  ExpectInputErrorNaming(faces_ply, "truncated or corrupt");
  const std::string bad_type = TempPath("bad_type.ply");
  WriteFile(bad_type, "ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nproperty float y\n"
                      "property float z\nend_header\n0 0 0\n");
  ExpectInputErrorNaming(bad_type, "unknown type 'quux'");
  // No vertices at all is a valid, empty cloud.
  const std::string empty_ply = TempPath("no_vertices.ply");
  WriteFile(empty_ply, "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                       "property float z\nend_header\n");
  EXPECT_TRUE(LoadPointCloud(empty_ply).empty());
}

// Headers PCL would misread: an organized PLY whose obj_info grid is not its vertices (PCL
// sized the cloud by the grid: an abort past its end, or gigabytes for one vertex), a list
// among the vertices' properties (PCL sized every vertex by the first one's lists), an ASCII
// PCD line of blanks (PCL made a point at the origin of it and dropped a real one).
TEST(PointCloudTest, HeadersPclWouldMisreadAreRefused) {
  const std::string vertex3 = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string body = "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  ExpectTextRefused("grid_short.ply", "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 1\n" + vertex3 + body,
                    "obj_info num_cols 2 × num_rows 1 is not its 4 vertices");
  ExpectTextRefused("grid_huge.ply", "ply\nformat ascii 1.0\nobj_info num_cols 30000\nobj_info num_rows 30000\n" + vertex3 + body,
                    "num_cols 30000 × num_rows 30000 is not its 4 vertices");
  ExpectTextRefused("grid_half.ply", "ply\nformat ascii 1.0\nobj_info num_cols 4\n" + vertex3 + body,
                    "num_rows (none)");
  const std::string grid = TempPath("grid_fine.ply");
  WriteFile(grid, "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\n" + vertex3 + body);
  const PointCloud organized = LoadPointCloud(grid);
  EXPECT_EQ(organized.points.size(), 4u);
  ExpectTextRefused("vertex_list.ply",
                    "ply\nformat ascii 1.0\nelement vertex 2\nproperty list uchar float extra\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n2 5 5 0 0 0\n1 5 1 0 0\n",
                    "its vertices have a list property 'extra'");
  ExpectTextRefused("blank_line.pcd",
                    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0.1 0.2 0.3\r\n \r\n0.4 0.5 0.6\r\n0.7 0.8 0.9\r\n",
                    "data line 2 has no values (only blanks)");
  ExpectTextRefused("points_not_grid.pcd",
                    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
                    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0\n1 0 0\n0 1 0\n",
                    "its header's POINTS 3 is not WIDTH × HEIGHT = 2 × 2");
}

TEST(PointCloudTest, KinectSceneLoads) {
  const std::string path = std::string(FG_SHARED_DATA_DIR) + "/milk_cartoon_all_small_clorox.pcd";
  const PointCloud c = LoadPcd(path);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_TRUE(c.organized());
  EXPECT_TRUE(c.has_colors());
  const int finite = CountFinite(c);
  EXPECT_GT(finite, 200000);  // the Kinect misses some pixels (shadows, far range)
  EXPECT_LT(finite, 640 * 480);
}

}  // namespace
}  // namespace fg::perception
