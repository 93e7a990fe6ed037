// The task-map value type and its on-disk store: validation, exact round trips, lookup by
// signature, and every way a file can be untrustworthy (corrupt, truncated, foreign, another
// version, another signature), plus concurrent saves and hostile signatures.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "fg/models/error.h"
#include "fg/planning/task_map.h"

namespace fg::planning {
namespace {

namespace fs = std::filesystem;

unsigned TestSeed() {
  const char* s = std::getenv("FG_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20081201u;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void PutU32(std::string* bytes, size_t offset, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

// Recomputes both CRCs of a serialized map (header layout of task_map.h).
void Reseal(std::string* bytes) {
  PutU32(bytes, 24, Crc32(std::string_view(*bytes).substr(32)));
  PutU32(bytes, 28, Crc32(std::string_view(*bytes).substr(0, 28)));
}

constexpr std::string_view kHand = "asimo_right_hand";

// A random but valid map: n samples with 0–4 contacts each, labelled into two clusters and
// some outliers.
TaskMap MakeMap(const std::string& signature, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TaskMapHeader header;
  header.object_signature = signature;
  header.hand_name = std::string(kHand);
  header.parameters.seed = 0xDEADBEEFCAFEull + seed;
  header.parameters.num_requested = n;
  header.parameters.num_attempts = 7 * n + 3;
  header.parameters.quality.friction_coefficient = 0.45;
  header.parameters.quality.num_cone_edges = 6;
  header.parameters.quality.torque_length_m = 0.12;
  header.parameters.quality.torque_reference_O = Eigen::Vector3d(0.01, -0.02, 0.3);
  header.parameters.clustering.linkage = Linkage::kWard;
  header.parameters.clustering.cut_distance = 0.07;
  header.parameters.clustering.cut_at_largest_gap = true;
  header.parameters.clustering.min_cluster_size = 3;
  header.parameters.clustering.weights = (Eigen::VectorXd(6) << 1, 1, 1, 0.1, 0.1, 0.1).finished();
  header.parameters.counters = {{"collision_at_placement", 41}, {"no_contact", 17}};
  header.parameters.roll_check.roll_rad = 0.35;
  header.parameters.roll_check.point_H = Eigen::Vector3d(0.0, 0.001, 0.035);
  header.parameters.roll_check.axis_H = Eigen::Vector3d(0.0, 1.0, 0.0);
  header.parameters.roll_check.torsional_friction_m = 0.005;
  std::vector<TaskMapSample> samples(n);
  std::vector<TaskMapCluster> clusters(2);
  for (int i = 0; i < n; ++i) {
    TaskMapSample& s = samples[i];
    s.p_OH = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.q_OH = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    s.quality = i == 0 ? -0.0 : u(rng) * 0.3;  // a negative zero must survive too
    s.cluster = i % 5 == 4 ? -1 : i % 2;
    s.holds_at_roll = i % 3 - 1;  // unchecked, no, yes
    const int num_contacts = i % 5;
    for (int k = 0; k < num_contacts; ++k) {
      GraspContact c;
      c.p_OC = Eigen::Vector3d(u(rng), u(rng), u(rng));
      c.n_O = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      c.penetration_m = 1e-3 * std::abs(u(rng));
      s.contacts.push_back(c);
    }
    if (s.cluster >= 0) {
      TaskMapCluster& k = clusters[s.cluster];
      ++k.size;
      k.p_mean_OH += s.p_OH;
      k.best_sample = i;
    }
  }
  for (TaskMapCluster& k : clusters) {
    k.p_mean_OH /= std::max(k.size, 1);
    k.q_mean_OH = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  }
  return TaskMap::Create(std::move(header), std::move(samples), std::move(clusters));
}

class TaskMapStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("fg_task_map_store_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    dir_ = root_ / "maps";
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  fs::path dir_;
};

TEST(TaskMapTest, CreateValidates) {
  const TaskMap good = MakeMap("basket", 12, 1);
  auto rebuild = [&](auto&& mutate) {
    TaskMapHeader header = good.header();
    std::vector<TaskMapSample> samples = good.samples();
    std::vector<TaskMapCluster> clusters = good.clusters();
    mutate(&header, &samples, &clusters);
    return TaskMap::Create(header, samples, clusters);
  };
  EXPECT_NO_THROW(rebuild([](auto*, auto*, auto*) {}));
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) { h->object_signature.clear(); }),
               InputError);
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) { h->hand_name.clear(); }), InputError);
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) {
                 h->parameters.quality.friction_coefficient = -1.0;
               }),
               InputError);
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) {
                 h->parameters.clustering.weights = Eigen::VectorXd::Ones(5);
               }),
               InputError);
  EXPECT_THROW(rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) {
                 (*s)[3].q_OH.coeffs() *= 1.01;  // not unit
               }),
               InputError);
  EXPECT_THROW(rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[3].cluster = 2; }),
               InputError);
  EXPECT_THROW(
      rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[2].p_OH.x() = std::nan(""); }),
      InputError);
  EXPECT_THROW(
      rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[3].contacts[0].n_O *= 2.0; }),
      InputError);
  EXPECT_THROW(rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[2].holds_at_roll = 2; }),
               InputError);
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) { h->parameters.roll_check.roll_rad = 0.0; }),
               InputError)
      << "roll-checked samples need the check that made them";
  EXPECT_THROW(rebuild([](TaskMapHeader* h, auto*, auto*) { h->parameters.roll_check.axis_H.setZero(); }),
               InputError);
  // Cluster sizes must match the labels.
  EXPECT_THROW(rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[0].cluster = -1; }),
               InputError);
  EXPECT_THROW(rebuild([](auto*, auto*, std::vector<TaskMapCluster>* c) {
                 (*c)[0].best_sample = 1;  // sample 1 is in cluster 1
               }),
               InputError);
  try {
    rebuild([](auto*, std::vector<TaskMapSample>* s, auto*) { (*s)[3].cluster = 7; });
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 3"), std::string::npos) << e.what();
  }
}

TEST(TaskMapTest, Features) {
  TaskMapSample s;
  s.p_OH = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.q_OH = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix<double, 6, 1> f = s.PoseFeature();
  EXPECT_NEAR((f.head<3>() - s.p_OH).norm(), 0.0, 1e-15);
  EXPECT_NEAR((f.tail<3>() - Eigen::Vector3d(0, 0, M_PI / 2)).norm(), 0.0, 1e-12);
  // The hand's y axis rotated by 90° about z points along −x: φ = π, θ = π/2.
  const Eigen::Matrix<double, 5, 1> t = s.TaskFeature(Eigen::Vector3d::UnitY());
  EXPECT_NEAR(std::abs(t[3]), M_PI, 1e-12);
  EXPECT_NEAR(t[4], M_PI / 2, 1e-12);
  // Its z axis stays up: θ = 0.
  EXPECT_NEAR(s.TaskFeature(Eigen::Vector3d::UnitZ())[4], 0.0, 1e-12);
  EXPECT_THROW(s.TaskFeature(Eigen::Vector3d::Zero()), InputError);
  EXPECT_TRUE(s.X_OH().isApprox(Eigen::Translation3d(s.p_OH) * s.q_OH));
}

TEST(TaskMapTest, ClusterTaskMapLabelsSamplesAndSummarizesClusters) {
  // Two groups of poses: near (0, 0, 0.3) pointing one way, near (0.3, 0, 0) another.
  TaskMapHeader header;
  header.object_signature = "two-groups";
  header.hand_name = "hand";
  std::vector<TaskMapSample> samples;
  std::mt19937 rng(TestSeed());
  std::normal_distribution<double> noise(0.0, 0.005);
  for (int i = 0; i < 60; ++i) {
    TaskMapSample s;
    const bool a = i % 3 != 0;
    s.p_OH = (a ? Eigen::Vector3d(0, 0, 0.3) : Eigen::Vector3d(0.3, 0, 0)) +
             Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const double angle = (a ? 0.2 : 1.5) + noise(rng);
    s.q_OH = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
    s.quality = -0.01 * i;
    samples.push_back(s);
  }
  // One stray sample far from both.
  TaskMapSample stray;
  stray.p_OH = Eigen::Vector3d(-1, -1, -1);
  samples.push_back(stray);
  const TaskMap raw = TaskMap::Create(header, samples, {});
  ClusteringOptions options;
  options.cut_distance = 0.1;
  options.min_cluster_size = 5;
  ClusteringResult result;
  const TaskMap map = ClusterTaskMap(raw, options, &result);
  ASSERT_EQ(map.num_clusters(), 2);
  EXPECT_EQ(map.clusters()[0].size, 40);
  EXPECT_EQ(map.clusters()[1].size, 20);
  EXPECT_EQ(map.samples().back().cluster, -1);
  EXPECT_EQ(result.num_outliers, 1);
  EXPECT_TRUE(map.parameters().clustering.cut_distance == 0.1);
  const TaskMapCluster& big = map.clusters()[0];
  EXPECT_LT((big.p_mean_OH - Eigen::Vector3d(0, 0, 0.3)).norm(), 0.01);
  EXPECT_LT(big.q_mean_OH.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))),
            0.01);
  // Best = lowest quality among members: the highest index of group a (quality −0.01 i).
  EXPECT_EQ(big.best_sample, 59);
  ASSERT_GE(big.medoid_sample, 0);
  EXPECT_EQ(map.samples()[big.medoid_sample].cluster, 0);
  EXPECT_EQ(map.clusters()[1].best_sample, 57);
}

TEST(TaskMapTest, Crc32CheckValue) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(Crc32(""), 0u);
}

TEST(TaskMapTest, EncodeDecodeIsExact) {
  const TaskMap map = MakeMap("mug/2024:red", 40, 2);
  const std::string bytes = EncodeTaskMap(map);
  const TaskMapLoadResult back = DecodeTaskMap(bytes, "memory");
  ASSERT_TRUE(back.status.ok()) << back.status.message;
  ASSERT_TRUE(back.map.has_value());
  EXPECT_TRUE(*back.map == map);
  EXPECT_TRUE(std::signbit(back.map->samples()[0].quality));  // −0.0 kept bit for bit
  EXPECT_TRUE(back.map->parameters().quality.torque_reference_O ==
              map.parameters().quality.torque_reference_O);
  // Equality is not vacuous: one changed bit of one coordinate is a different map.
  std::vector<TaskMapSample> samples = map.samples();
  samples[7].p_OH.y() = std::nextafter(samples[7].p_OH.y(), 10.0);
  EXPECT_FALSE(TaskMap::Create(map.header(), samples, map.clusters()) == map);
}

TEST_F(TaskMapStoreTest, SaveLoadRoundTrip) {
  const TaskMapStore store(dir_);
  const TaskMap map = MakeMap("basket-v1", 200, 3);
  const TaskMapStoreStatus saved = store.Save(map);
  ASSERT_TRUE(saved.ok()) << saved.message;
  EXPECT_EQ(saved.path, store.PathFor("basket-v1", kHand));
  EXPECT_TRUE(fs::is_regular_file(saved.path));
  const TaskMapLoadResult loaded = store.Load("basket-v1", kHand);
  ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
  EXPECT_TRUE(*loaded.map == map);
  EXPECT_EQ(loaded.map->format_version(), kTaskMapFormatVersion);
  const std::vector<TaskMapStoreEntry> entries = store.List();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_TRUE(entries[0].status.ok());
  EXPECT_EQ(entries[0].object_signature, "basket-v1");
  EXPECT_EQ(entries[0].num_samples, 200);
  EXPECT_EQ(entries[0].num_clusters, 2);
  // Nothing else was left in the directory (no temp files).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(TaskMapStoreTest, LookupBySignatureAndCacheMiss) {
  const TaskMapStore store(dir_);
  EXPECT_EQ(store.Load("basket", kHand).status.code, TaskMapStoreCode::kNotFound);  // no directory yet
  EXPECT_TRUE(store.List().empty());
  const TaskMap basket = MakeMap("basket", 30, 4);
  const TaskMap mug = MakeMap("mug", 20, 5);
  ASSERT_TRUE(store.Save(basket).ok());
  ASSERT_TRUE(store.Save(mug).ok());
  const std::optional<TaskMap> b = store.Find("basket", kHand);
  const std::optional<TaskMap> m = store.Find("mug", kHand);
  ASSERT_TRUE(b && m);
  EXPECT_TRUE(*b == basket);
  EXPECT_TRUE(*m == mug);
  EXPECT_FALSE(*b == mug);
  EXPECT_FALSE(store.Find("teapot", kHand).has_value());
  const TaskMapLoadResult miss = store.Load("teapot", kHand);
  EXPECT_EQ(miss.status.code, TaskMapStoreCode::kNotFound);
  EXPECT_FALSE(miss.map.has_value());
  EXPECT_NE(miss.status.message.find(store.PathFor("teapot", kHand).string()), std::string::npos);
  EXPECT_EQ(store.List().size(), 2u);
  // Saving again replaces the map of that signature only.
  const TaskMap basket2 = MakeMap("basket", 35, 6);
  ASSERT_TRUE(store.Save(basket2).ok());
  EXPECT_TRUE(*store.Find("basket", kHand) == basket2);
  EXPECT_TRUE(*store.Find("mug", kHand) == mug);
}

TEST_F(TaskMapStoreTest, EveryCorruptByteIsDetected) {
  const TaskMapStore store(dir_);
  const TaskMap map = MakeMap("small", 6, 7);
  ASSERT_TRUE(store.Save(map).ok());
  const fs::path path = store.PathFor("small", kHand);
  const std::string good = ReadBytes(path);
  // Through the file: one flipped payload byte.
  std::string bad = good;
  bad[bad.size() / 2] ^= 0x10;
  WriteBytes(path, bad);
  const TaskMapLoadResult loaded = store.Load("small", kHand);
  EXPECT_EQ(loaded.status.code, TaskMapStoreCode::kChecksumMismatch) << loaded.status.message;
  EXPECT_FALSE(loaded.map.has_value());
  EXPECT_NE(loaded.status.message.find(path.string()), std::string::npos) << loaded.status.message;
  EXPECT_NE(loaded.status.message.find("checksum"), std::string::npos) << loaded.status.message;
  EXPECT_FALSE(store.Find("small", kHand).has_value());
  // List reports it too.
  const auto entries = store.List();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].status.code, TaskMapStoreCode::kChecksumMismatch);
  EXPECT_TRUE(entries[0].object_signature.empty());
  // Every single-bit flip anywhere in the file is caught (CRC-32 detects all of them).
  for (size_t i = 0; i < good.size(); ++i) {
    for (const int bit : {0, 7}) {
      std::string flipped = good;
      flipped[i] ^= static_cast<char>(1 << bit);
      const TaskMapLoadResult r = DecodeTaskMap(flipped, "flipped");
      EXPECT_FALSE(r.status.ok()) << "byte " << i << " bit " << bit;
      EXPECT_FALSE(r.map.has_value());
    }
  }
  // The cure is a rebuild: saving replaces the corrupt file.
  ASSERT_TRUE(store.Save(map).ok());
  EXPECT_TRUE(*store.Find("small", kHand) == map);
}

TEST_F(TaskMapStoreTest, TruncatedFileIsDetected) {
  const TaskMapStore store(dir_);
  ASSERT_TRUE(store.Save(MakeMap("cut", 10, 8)).ok());
  const fs::path path = store.PathFor("cut", kHand);
  const std::string good = ReadBytes(path);
  for (size_t length = 0; length < good.size(); ++length) {
    const TaskMapLoadResult r = DecodeTaskMap(std::string_view(good).substr(0, length), "cut");
    EXPECT_EQ(r.status.code, TaskMapStoreCode::kTruncated)
        << "length " << length << ": " << r.status.message;
  }
  fs::resize_file(path, good.size() - 9);
  const TaskMapLoadResult r = store.Load("cut", kHand);
  EXPECT_EQ(r.status.code, TaskMapStoreCode::kTruncated) << r.status.message;
  EXPECT_NE(r.status.message.find(path.string()), std::string::npos) << r.status.message;
  EXPECT_NE(r.status.message.find("truncated"), std::string::npos) << r.status.message;
  // Extra bytes after the payload are not trusted either.
  WriteBytes(path, good + "x");
  EXPECT_EQ(store.Load("cut", kHand).status.code, TaskMapStoreCode::kMalformed);
}

TEST_F(TaskMapStoreTest, ForeignFileIsDetected) {
  const TaskMapStore store(dir_);
  fs::create_directories(dir_);
  const fs::path path = store.PathFor("foreign", kHand);
  WriteBytes(path, "solid basket\n  facet normal 0 0 1\nendsolid\n");
  TaskMapLoadResult r = store.Load("foreign", kHand);
  EXPECT_EQ(r.status.code, TaskMapStoreCode::kForeign) << r.status.message;
  EXPECT_NE(r.status.message.find(path.string()), std::string::npos);
  EXPECT_NE(r.status.message.find("magic"), std::string::npos) << r.status.message;
  WriteBytes(path, "\x89PNG\r\n\x1a\n0000000000000000000000000000000000000");
  EXPECT_EQ(store.Load("foreign", kHand).status.code, TaskMapStoreCode::kForeign);
  WriteBytes(path, "abc");
  EXPECT_EQ(store.Load("foreign", kHand).status.code, TaskMapStoreCode::kForeign);
  // A directory where the file should be is an I/O problem, not a crash.
  fs::remove(path);
  fs::create_directories(path);
  EXPECT_EQ(store.Load("foreign", kHand).status.code, TaskMapStoreCode::kIoError);
  // So is a FIFO there, at once (its open blocked until a writer came: a lookup hung).
  fs::remove(path);
  ASSERT_EQ(mkfifo(path.c_str(), 0600), 0);
  const TaskMapLoadResult fifo = store.Load("foreign", kHand);
  EXPECT_EQ(fifo.status.code, TaskMapStoreCode::kIoError);
  EXPECT_NE(fifo.status.message.find("not a regular file"), std::string::npos) << fifo.status.message;
  EXPECT_EQ(store.List().size(), 1u);  // listed with its error, not waited on
  fs::remove(path);
}

TEST_F(TaskMapStoreTest, OtherVersionIsDetected) {
  const TaskMapStore store(dir_);
  ASSERT_TRUE(store.Save(MakeMap("versioned", 5, 9)).ok());
  const fs::path path = store.PathFor("versioned", kHand);
  std::string bytes = ReadBytes(path);
  PutU32(&bytes, 8, kTaskMapFormatVersion + 1);
  Reseal(&bytes);  // a well-formed file of a future version
  WriteBytes(path, bytes);
  const TaskMapLoadResult r = store.Load("versioned", kHand);
  EXPECT_EQ(r.status.code, TaskMapStoreCode::kUnsupportedVersion) << r.status.message;
  EXPECT_NE(r.status.message.find("reads version " + std::to_string(kTaskMapFormatVersion)), std::string::npos)
      << r.status.message;
  EXPECT_NE(r.status.message.find(path.string()), std::string::npos);
  EXPECT_FALSE(store.Find("versioned", kHand).has_value());
}

// A flipped bit in the version field is corruption (the header's checksum), not another version.
TEST_F(TaskMapStoreTest, AFlippedVersionBitIsCorruptionNotAVersion) {
  const TaskMapStore store(dir_);
  ASSERT_TRUE(store.Save(MakeMap("flipped", 5, 9)).ok());
  const fs::path path = store.PathFor("flipped", kHand);
  std::string bytes = ReadBytes(path);
  bytes[8] = static_cast<char>(bytes[8] ^ 0x04);
  WriteBytes(path, bytes);
  EXPECT_EQ(store.Load("flipped", kHand).status.code, TaskMapStoreCode::kChecksumMismatch);
}

// Big files: one that is no task map is refused by its first bytes (not read whole), one with
// the magic beyond a task map's size by its size; neither is allocated (sparse files here).
TEST_F(TaskMapStoreTest, BigFilesAreRefusedWithoutReadingThem) {
  const TaskMapStore store(dir_);
  fs::create_directories(dir_);
  const fs::path path = store.PathFor("big", kHand);
  WriteBytes(path, "not a map");
  fs::resize_file(path, std::uintmax_t{200} << 20);
  EXPECT_EQ(store.Load("big", kHand).status.code, TaskMapStoreCode::kForeign);
  WriteBytes(path, std::string("\x89" "FGTMAP\n", 8));
  fs::resize_file(path, std::uintmax_t{300} << 20);
  const TaskMapLoadResult huge = store.Load("big", kHand);
  EXPECT_EQ(huge.status.code, TaskMapStoreCode::kMalformed) << huge.status.message;
  EXPECT_NE(huge.status.message.find("more than a task map may"), std::string::npos) << huge.status.message;
  fs::remove(path);
}

// A store path that cannot be listed (a file where the directory should be) says so.
TEST_F(TaskMapStoreTest, AStoreThatCannotBeListedSaysSo) {
  fs::create_directories(dir_);
  const fs::path file = dir_ / "not_a_directory";
  WriteBytes(file, "x");
  TaskMapStoreStatus error;
  EXPECT_TRUE(TaskMapStore(file).List(&error).empty());
  EXPECT_EQ(error.code, TaskMapStoreCode::kIoError) << error.message;
  EXPECT_NE(error.message.find("cannot list"), std::string::npos) << error.message;
  // A store not created yet is an empty one.
  TaskMapStore(dir_ / "later").List(&error);
  EXPECT_TRUE(error.ok()) << error.message;
}

// A temp file an interrupted save left (older than ten minutes) goes with the next save of the
// map; a recent one (a save under way in another process) stays.
TEST_F(TaskMapStoreTest, TempFilesOfCrashedSavesAreRemoved) {
  const TaskMapStore store(dir_);
  const TaskMap map = MakeMap("crashed", 5, 3);
  ASSERT_TRUE(store.Save(map).ok());
  const fs::path path = store.PathFor("crashed", kHand);
  fs::path old_temp = path, new_temp = path;
  old_temp += ".tmp-99999-1";
  new_temp += ".tmp-99999-2";
  WriteBytes(old_temp, "half a map");
  WriteBytes(new_temp, "half a map");
  fs::last_write_time(old_temp, fs::file_time_type::clock::now() - std::chrono::hours(1));
  ASSERT_TRUE(store.Save(map).ok());
  EXPECT_FALSE(fs::exists(old_temp));
  EXPECT_TRUE(fs::exists(new_temp));
  fs::remove(new_temp);
}

// Checksums intact but the content breaks an invariant: validation still runs.
TEST_F(TaskMapStoreTest, ValidContainerWithInvalidContentIsRejected) {
  const TaskMap map = MakeMap("sealed", 4, 10);
  std::string bytes = EncodeTaskMap(map);
  // The first sample's quaternion w sits right after its position; find it by value.
  const double w = map.samples()[0].q_OH.w();
  std::string pattern(8, '\0');
  std::memcpy(pattern.data(), &w, 8);
  const size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  const double doubled = 2.0 * w;
  std::memcpy(bytes.data() + at, &doubled, 8);
  Reseal(&bytes);
  const TaskMapLoadResult r = DecodeTaskMap(bytes, "sealed.fgtm");
  EXPECT_EQ(r.status.code, TaskMapStoreCode::kMalformed) << r.status.message;
  EXPECT_NE(r.status.message.find("quaternion"), std::string::npos) << r.status.message;
  // A count larger than the file is a parse error, not an allocation of gigabytes. With two
  // samples (and num_requested ≠ 2) the only u64 of value 2 is the sample count.
  const TaskMap two = MakeMap("s", 2, 11);
  TaskMapHeader header = two.header();
  header.parameters.num_requested = 5;
  std::string huge = EncodeTaskMap(TaskMap::Create(header, two.samples(), two.clusters()));
  const std::string u64_two("\x02\0\0\0\0\0\0\0", 8);
  const size_t samples_count = huge.find(u64_two, 32);
  ASSERT_NE(samples_count, std::string::npos);
  ASSERT_EQ(huge.find(u64_two, samples_count + 1), std::string::npos);
  huge[samples_count + 6] = '\x7f';
  Reseal(&huge);
  EXPECT_EQ(DecodeTaskMap(huge, "huge").status.code, TaskMapStoreCode::kMalformed);
}

TEST_F(TaskMapStoreTest, ConcurrentSavesLeaveAValidFile) {
  const TaskMapStore store(dir_);
  const TaskMap a = MakeMap("contested", 300, 12);
  const TaskMap b = MakeMap("contested", 250, 13);
  ASSERT_FALSE(a == b);
  ASSERT_TRUE(store.Save(a).ok());
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::atomic<int> reads{0};
  std::thread reader([&] {
    while (!stop) {
      const TaskMapLoadResult r = store.Load("contested", kHand);
      if (!r.status.ok() || !(*r.map == a || *r.map == b)) ++failures;
      ++reads;
    }
  });
  auto writer = [&](const TaskMap& map) {
    for (int i = 0; i < 40; ++i) {
      if (!store.Save(map).ok()) ++failures;
    }
  };
  std::thread t1(writer, std::cref(a));
  std::thread t2(writer, std::cref(b));
  t1.join();
  t2.join();
  stop = true;
  reader.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GT(reads.load(), 0);
  const std::optional<TaskMap> last = store.Find("contested", kHand);
  ASSERT_TRUE(last.has_value());
  EXPECT_TRUE(*last == a || *last == b);
  // One file, no leftover temp files.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(TaskMapStoreTest, HostileSignaturesStayInTheDirectory) {
  const TaskMapStore store(dir_);
  const std::vector<std::string> signatures = {
      "../x", "../../etc/passwd",          "/abs/path",          "a/b", "a_b", "..", ".", "~",
      "a\\b", std::string("nul\0byte", 8), std::string(600, '/')};
  std::set<fs::path> paths;
  for (const std::string& s : signatures) {
    const fs::path p = store.PathFor(s, kHand);
    EXPECT_EQ(p.parent_path(), dir_) << s;
    const std::string name = p.filename().string();
    EXPECT_EQ(name.find('/'), std::string::npos) << name;
    EXPECT_EQ(name.find(".."), std::string::npos) << name;
    EXPECT_EQ(name.find('\0'), std::string::npos) << name;
    EXPECT_LE(name.size(), 80u) << name;
    paths.insert(p);
  }
  EXPECT_EQ(paths.size(), signatures.size());  // distinct signatures, distinct files
  for (const std::string& s : signatures) {
    ASSERT_TRUE(store.Save(MakeMap(s, 3, 14)).ok()) << s;
  }
  for (const std::string& s : signatures) {
    const std::optional<TaskMap> m = store.Find(s, kHand);
    ASSERT_TRUE(m.has_value()) << s;
    EXPECT_EQ(m->object_signature(), s);
  }
  // Nothing was written outside the store's directory.
  for (const auto& entry : fs::recursive_directory_iterator(root_)) {
    EXPECT_EQ(entry.path().parent_path(), entry.is_directory() ? root_ : dir_) << entry.path();
  }
  EXPECT_EQ(store.List().size(), signatures.size());
}

// A valid file of one signature under another's name (e.g. a hash collision or a copy) is
// reported, not served.
TEST_F(TaskMapStoreTest, FileOfAnotherSignatureIsNotServed) {
  const TaskMapStore store(dir_);
  ASSERT_TRUE(store.Save(MakeMap("left", 5, 15)).ok());
  fs::copy_file(store.PathFor("left", kHand), store.PathFor("right", kHand));
  const TaskMapLoadResult r = store.Load("right", kHand);
  EXPECT_EQ(r.status.code, TaskMapStoreCode::kSignatureMismatch) << r.status.message;
  EXPECT_FALSE(r.map.has_value());
  int mismatched = 0;
  for (const TaskMapStoreEntry& e : store.List()) {
    mismatched += e.status.code == TaskMapStoreCode::kSignatureMismatch;
  }
  EXPECT_EQ(mismatched, 1);
}

}  // namespace
}  // namespace fg::planning
