#include "fg/planning/task_map.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr size_t kMaxSignatureBytes = 1024;
constexpr size_t kMaxHandNameBytes = 256;
constexpr double kUnitTolerance = 1e-6;
constexpr char kFileExtension[] = ".fgtm";
constexpr size_t kMaxPrefixChars = 40;
constexpr size_t kMaxHandPrefixChars = 24;
// Refuse to read files beyond this size: no task map comes near it (100 000 samples, the CLI's
// most, take ~35 MB), and a corrupt length must not make us allocate gigabytes.
constexpr std::int64_t kMaxFileBytes = std::int64_t{1} << 28;

// "\x89FGTMAP\n": the high byte catches 7-bit transfers, the newline text-mode conversions.
constexpr std::array<char, 8> kMagic = {'\x89', 'F', 'G', 'T', 'M', 'A', 'P', '\n'};
constexpr size_t kHeaderBytes = 32;
constexpr size_t kHeaderCrcOffset = 28;

bool IsUnit(const Eigen::Quaterniond& q) { return std::abs(q.norm() - 1.0) <= kUnitTolerance; }

// ---------------------------------------------------------------------------------------------
// Checksums.

constexpr std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = MakeCrcTable();

std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

// ---------------------------------------------------------------------------------------------
// Little-endian encoding.

class Writer {
 public:
  void U8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  void I32(std::int32_t v) { U32(static_cast<std::uint32_t>(v)); }
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v) {
    std::uint64_t bits = 0;
    static_assert(sizeof(bits) == sizeof(v));
    std::memcpy(&bits, &v, sizeof(v));
    U64(bits);
  }
  void Str(std::string_view s) {
    U32(static_cast<std::uint32_t>(s.size()));
    out_.append(s.data(), s.size());
  }
  void Vec3(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) F64(v[i]);
  }
  void Quat(const Eigen::Quaterniond& q) {
    F64(q.w());
    F64(q.x());
    F64(q.y());
    F64(q.z());
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  size_t remaining() const { return bytes_.size() - pos_; }
  size_t position() const { return pos_; }

  std::uint8_t U8() { return static_cast<std::uint8_t>(Take(1)[0]); }
  std::uint32_t U32() {
    const char* p = Take(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t{static_cast<unsigned char>(p[i])} << (8 * i);
    return v;
  }
  std::uint64_t U64() {
    const char* p = Take(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t{static_cast<unsigned char>(p[i])} << (8 * i);
    return v;
  }
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  std::int64_t I64() { return static_cast<std::int64_t>(U64()); }
  double F64() {
    const std::uint64_t bits = U64();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  std::string Str(const char* what, size_t max_bytes) {
    const std::uint32_t n = U32();
    if (n > max_bytes) {
      throw ParseError(internal::Concat(what, " has ", n, " bytes, more than ", max_bytes));
    }
    const char* p = Take(n);
    return std::string(p, n);
  }
  Eigen::Vector3d Vec3() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = F64();
    return v;
  }
  Eigen::Quaterniond Quat() {
    const double w = F64();
    const double x = F64();
    const double y = F64();
    const double z = F64();
    return Eigen::Quaterniond(w, x, y, z);
  }
  // A count of items of at least `min_item_bytes` each: must fit in what is left.
  size_t Count(std::uint64_t n, size_t min_item_bytes, const char* what) {
    if (n > remaining() / min_item_bytes) {
      throw ParseError(internal::Concat(what, " count ", n, " does not fit in the ", remaining(),
                                        " bytes left at offset ", pos_));
    }
    return static_cast<size_t>(n);
  }

 private:
  const char* Take(size_t n) {
    if (n > remaining()) {
      throw ParseError(internal::Concat("payload ends at offset ", bytes_.size(), " inside a ", n,
                                        "-byte field at offset ", pos_));
    }
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string_view bytes_;
  size_t pos_ = 0;
};

constexpr size_t kContactBytes = 7 * 8;
constexpr size_t kSampleMinBytes = 8 * 8 + 4 + 4 + 4;
constexpr size_t kClusterBytes = 4 + 7 * 8 + 4 + 4;

void WritePayload(const TaskMap& map, Writer* w) {
  w->Str(map.object_signature());
  w->Str(map.hand_name());
  const TaskMapParameters& p = map.parameters();
  w->U64(p.seed);
  w->I64(p.num_requested);
  w->I64(p.num_attempts);
  const GraspQualityOptions& q = p.quality;
  w->F64(q.friction_coefficient);
  w->I32(q.num_cone_edges);
  w->F64(q.torsional_friction_m);
  w->F64(q.torque_length_m);
  w->U8(q.torque_reference_O ? 1 : 0);
  w->Vec3(q.torque_reference_O.value_or(Eigen::Vector3d::Zero()));
  w->F64(q.boundary_tolerance);
  w->F64(q.rank_tolerance);
  const ClusteringOptions& c = p.clustering;
  w->U8(static_cast<std::uint8_t>(c.linkage));
  w->U8(c.cut_at_largest_gap ? 1 : 0);
  w->F64(c.cut_distance);
  w->I32(c.min_cluster_size);
  w->U32(static_cast<std::uint32_t>(c.weights.size()));
  for (Eigen::Index i = 0; i < c.weights.size(); ++i) w->F64(c.weights[i]);
  w->U32(static_cast<std::uint32_t>(p.counters.size()));
  for (const auto& [name, value] : p.counters) {
    w->Str(name);
    w->I64(value);
  }
  w->F64(p.roll_check.roll_rad);
  w->Vec3(p.roll_check.point_H);
  w->Vec3(p.roll_check.axis_H);
  w->F64(p.roll_check.torsional_friction_m);
  w->U64(map.samples().size());
  for (const TaskMapSample& s : map.samples()) {
    w->Vec3(s.p_OH);
    w->Quat(s.q_OH);
    w->F64(s.quality);
    w->I32(s.cluster);
    w->I32(s.holds_at_roll);
    w->U32(static_cast<std::uint32_t>(s.contacts.size()));
    for (const GraspContact& k : s.contacts) {
      w->Vec3(k.p_OC);
      w->Vec3(k.n_O);
      w->F64(k.penetration_m);
    }
  }
  w->U32(static_cast<std::uint32_t>(map.clusters().size()));
  for (const TaskMapCluster& k : map.clusters()) {
    w->I32(k.size);
    w->Vec3(k.p_mean_OH);
    w->Quat(k.q_mean_OH);
    w->I32(k.best_sample);
    w->I32(k.medoid_sample);
  }
}

TaskMap ReadPayload(Reader* r) {
  TaskMapHeader header;
  header.object_signature = r->Str("object signature", kMaxSignatureBytes);
  header.hand_name = r->Str("hand name", kMaxHandNameBytes);
  TaskMapParameters& p = header.parameters;
  p.seed = r->U64();
  p.num_requested = r->I64();
  p.num_attempts = r->I64();
  GraspQualityOptions& q = p.quality;
  q.friction_coefficient = r->F64();
  q.num_cone_edges = r->I32();
  q.torsional_friction_m = r->F64();
  q.torque_length_m = r->F64();
  const std::uint8_t has_reference = r->U8();
  const Eigen::Vector3d reference = r->Vec3();
  if (has_reference > 1) throw ParseError("torque reference flag is neither 0 nor 1");
  if (has_reference == 1) q.torque_reference_O = reference;
  q.boundary_tolerance = r->F64();
  q.rank_tolerance = r->F64();
  ClusteringOptions& c = p.clustering;
  const std::uint8_t linkage = r->U8();
  if (linkage > static_cast<std::uint8_t>(Linkage::kWard)) {
    throw ParseError(internal::Concat("linkage code ", int{linkage}, " is unknown"));
  }
  c.linkage = static_cast<Linkage>(linkage);
  const std::uint8_t largest_gap = r->U8();
  if (largest_gap > 1) throw ParseError("largest-gap cut flag is neither 0 nor 1");
  c.cut_at_largest_gap = largest_gap == 1;
  c.cut_distance = r->F64();
  c.min_cluster_size = r->I32();
  const size_t num_weights = r->Count(r->U32(), 8, "clustering weight");
  c.weights.resize(static_cast<Eigen::Index>(num_weights));
  for (size_t i = 0; i < num_weights; ++i) c.weights[static_cast<Eigen::Index>(i)] = r->F64();
  const size_t num_counters = r->Count(r->U32(), 4 + 8, "counter");
  for (size_t i = 0; i < num_counters; ++i) {
    std::string name = r->Str("counter name", kMaxSignatureBytes);
    const std::int64_t value = r->I64();
    p.counters.emplace_back(std::move(name), value);
  }
  p.roll_check.roll_rad = r->F64();
  p.roll_check.point_H = r->Vec3();
  p.roll_check.axis_H = r->Vec3();
  p.roll_check.torsional_friction_m = r->F64();
  const size_t num_samples = r->Count(r->U64(), kSampleMinBytes, "sample");
  std::vector<TaskMapSample> samples(num_samples);
  for (TaskMapSample& s : samples) {
    s.p_OH = r->Vec3();
    s.q_OH = r->Quat();
    s.quality = r->F64();
    s.cluster = r->I32();
    s.holds_at_roll = r->I32();
    const size_t num_contacts = r->Count(r->U32(), kContactBytes, "contact");
    s.contacts.resize(num_contacts);
    for (GraspContact& k : s.contacts) {
      k.p_OC = r->Vec3();
      k.n_O = r->Vec3();
      k.penetration_m = r->F64();
    }
  }
  const size_t num_clusters = r->Count(r->U32(), kClusterBytes, "cluster");
  std::vector<TaskMapCluster> clusters(num_clusters);
  for (TaskMapCluster& k : clusters) {
    k.size = r->I32();
    k.p_mean_OH = r->Vec3();
    k.q_mean_OH = r->Quat();
    k.best_sample = r->I32();
    k.medoid_sample = r->I32();
  }
  if (r->remaining() != 0) {
    throw ParseError(internal::Concat(r->remaining(), " unread bytes after the last cluster"));
  }
  return TaskMap::Create(std::move(header), std::move(samples), std::move(clusters));
}

std::uint32_t ReadU32At(std::string_view bytes, size_t offset) {
  Reader r(bytes.substr(offset, 4));
  return r.U32();
}
std::uint64_t ReadU64At(std::string_view bytes, size_t offset) {
  Reader r(bytes.substr(offset, 8));
  return r.U64();
}

TaskMapStoreStatus MakeStatus(TaskMapStoreCode code, const std::filesystem::path& path,
                              std::string message) {
  TaskMapStoreStatus status;
  status.code = code;
  status.path = path;
  status.message = std::move(message);
  return status;
}

std::string ErrnoText(int error) {
  return std::error_code(error, std::generic_category()).message();
}

// Reads a whole file; kNotFound if it does not exist.
TaskMapStoreStatus ReadFile(const std::filesystem::path& path, std::string* bytes) {
  // O_NONBLOCK: a FIFO (or a device) at the path must not block the open; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) {
      return MakeStatus(TaskMapStoreCode::kNotFound, path,
                        internal::Concat("no task map file ", path.string()));
    }
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat("cannot open ", path.string(), ": ", ErrnoText(error)));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat(path.string(), " is not a regular file"));
  }
  if (info.st_size > kMaxFileBytes) {
    ::close(fd);
    return MakeStatus(TaskMapStoreCode::kMalformed, path,
                      internal::Concat(path.string(), " has ", info.st_size,
                                       " bytes, more than a task map may (", kMaxFileBytes, ")"));
  }
  // A file that is no task map (its first bytes not the magic) is not read whole.
  if (info.st_size >= static_cast<std::int64_t>(kMagic.size())) {
    std::array<char, kMagic.size()> head{};
    if (::pread(fd, head.data(), head.size(), 0) == static_cast<ssize_t>(head.size()) && head != kMagic) {
      ::close(fd);
      bytes->assign(head.data(), head.size());  // decoding names it foreign
      return MakeStatus(TaskMapStoreCode::kOk, path, "");
    }
  }
  try {
    bytes->assign(static_cast<size_t>(info.st_size), '\0');
  } catch (const std::bad_alloc&) {
    ::close(fd);
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat("cannot read ", path.string(), ": ", info.st_size, " bytes do not fit in memory"));
  }
  size_t done = 0;
  while (done < bytes->size()) {
    const ssize_t n = ::read(fd, bytes->data() + done, bytes->size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      return MakeStatus(TaskMapStoreCode::kIoError, path,
                        internal::Concat("cannot read ", path.string(), ": ", ErrnoText(error)));
    }
    if (n == 0) break;  // the file shrank under us: decode reports the truncation
    done += static_cast<size_t>(n);
  }
  bytes->resize(done);
  ::close(fd);
  return MakeStatus(TaskMapStoreCode::kOk, path, "");
}

bool WriteAll(int fd, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::atomic<std::uint64_t> g_temp_counter{0};

std::string Hex32(std::uint32_t v) {
  char text[11];
  std::snprintf(text, sizeof(text), "0x%08x", static_cast<unsigned>(v));
  return text;
}

}  // namespace

bool SameOptions(const GraspQualityOptions& a, const GraspQualityOptions& b) {
  return a.friction_coefficient == b.friction_coefficient && a.num_cone_edges == b.num_cone_edges &&
         a.torsional_friction_m == b.torsional_friction_m &&
         a.torque_length_m == b.torque_length_m && a.torque_reference_O == b.torque_reference_O &&
         a.boundary_tolerance == b.boundary_tolerance && a.rank_tolerance == b.rank_tolerance;
}

bool SameOptions(const ClusteringOptions& a, const ClusteringOptions& b) {
  return a.linkage == b.linkage && a.cut_distance == b.cut_distance &&
         a.cut_at_largest_gap == b.cut_at_largest_gap &&
         a.min_cluster_size == b.min_cluster_size && a.weights.size() == b.weights.size() &&
         a.weights == b.weights;
}


// -------------------------------------------------------------------------------------------
// Samples, clusters, parameters.

Eigen::Isometry3d TaskMapSample::X_OH() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q_OH.normalized().toRotationMatrix();
  X.translation() = p_OH;
  return X;
}

Vector6d TaskMapSample::PoseFeature() const {
  const Eigen::AngleAxisd rotation(q_OH.normalized());
  Vector6d feature;
  feature << p_OH, rotation.angle() * rotation.axis();
  return feature;
}

Eigen::Matrix<double, 5, 1> TaskMapSample::TaskFeature(const Eigen::Vector3d& axis_H) const {
  FG_THROW_UNLESS(axis_H.allFinite() && axis_H.norm() > 0.0,
                  "TaskFeature: the hand axis must be finite and non-zero");
  const Eigen::Vector3d a = q_OH.normalized() * axis_H.normalized();
  Eigen::Matrix<double, 5, 1> feature;
  feature << p_OH, std::atan2(a.y(), a.x()), std::atan2(std::hypot(a.x(), a.y()), a.z());
  return feature;
}

bool TaskMapSample::operator==(const TaskMapSample& other) const {
  return p_OH == other.p_OH && q_OH.coeffs() == other.q_OH.coeffs() && quality == other.quality &&
         cluster == other.cluster && contacts == other.contacts && holds_at_roll == other.holds_at_roll;
}

bool TaskMapRollCheck::operator==(const TaskMapRollCheck& other) const {
  return roll_rad == other.roll_rad && point_H == other.point_H && axis_H == other.axis_H &&
         torsional_friction_m == other.torsional_friction_m;
}

Eigen::Isometry3d TaskMapCluster::X_OH() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q_mean_OH.normalized().toRotationMatrix();
  X.translation() = p_mean_OH;
  return X;
}

bool TaskMapCluster::operator==(const TaskMapCluster& other) const {
  return size == other.size && p_mean_OH == other.p_mean_OH &&
         q_mean_OH.coeffs() == other.q_mean_OH.coeffs() && best_sample == other.best_sample &&
         medoid_sample == other.medoid_sample;
}

bool TaskMapParameters::operator==(const TaskMapParameters& other) const {
  return seed == other.seed && num_requested == other.num_requested &&
         num_attempts == other.num_attempts && SameOptions(quality, other.quality) &&
         SameOptions(clustering, other.clustering) && counters == other.counters &&
         roll_check == other.roll_check;
}

// -------------------------------------------------------------------------------------------
// TaskMap.

TaskMap TaskMap::Create(TaskMapHeader header, std::vector<TaskMapSample> samples,
                        std::vector<TaskMapCluster> clusters) {
  const std::string& sig = header.object_signature;
  FG_THROW_UNLESS(!sig.empty() && sig.size() <= kMaxSignatureBytes,
                  "TaskMap: object signature has ", sig.size(), " bytes, expected 1–",
                  kMaxSignatureBytes);
  FG_THROW_UNLESS(!header.hand_name.empty() && header.hand_name.size() <= kMaxHandNameBytes,
                  "TaskMap: hand name has ", header.hand_name.size(), " bytes, expected 1–",
                  kMaxHandNameBytes);
  const TaskMapParameters& p = header.parameters;
  FG_THROW_UNLESS(p.num_requested >= 0 && p.num_attempts >= 0,
                  "TaskMap: num_requested = ", p.num_requested,
                  " and num_attempts = ", p.num_attempts, " must be ≥ 0");
  std::string why;
  FG_THROW_UNLESS(p.quality.IsValid(&why), "TaskMap: quality options: ", why);
  FG_THROW_UNLESS(p.clustering.IsValid(&why), "TaskMap: clustering options: ", why);
  const Eigen::Index num_weights = p.clustering.weights.size();
  FG_THROW_UNLESS(num_weights == 0 || num_weights == 6 || num_weights == 9,
                  "TaskMap: clustering has ", num_weights,
                  " weights, expected 0, 6 (the pose feature) or 9 (the contact feature)");
  for (const auto& [name, value] : p.counters) {
    FG_THROW_UNLESS(!name.empty() && name.size() <= kMaxSignatureBytes && value >= 0,
                    "TaskMap: counter '", name, "' = ", value,
                    " needs a name of 1–1024 bytes and a value ≥ 0");
  }
  const TaskMapRollCheck& roll = p.roll_check;
  FG_THROW_UNLESS(roll.roll_rad >= 0.0 && roll.roll_rad <= M_PI && roll.point_H.allFinite() &&
                      roll.axis_H.allFinite() && roll.axis_H.norm() > 0.0 &&
                      roll.torsional_friction_m >= 0.0 && std::isfinite(roll.torsional_friction_m),
                  "TaskMap: the roll check needs an angle in [0, π], a finite point, a non-zero axis and a "
                  "torsional friction ≥ 0");

  const int num_clusters = static_cast<int>(clusters.size());
  std::vector<int> members(clusters.size(), 0);
  for (size_t i = 0; i < samples.size(); ++i) {
    const TaskMapSample& s = samples[i];
    FG_THROW_UNLESS(s.p_OH.allFinite() && s.q_OH.coeffs().allFinite() && std::isfinite(s.quality),
                    "TaskMap: sample ", i, " is not finite");
    FG_THROW_UNLESS(IsUnit(s.q_OH), "TaskMap: sample ", i, " has a quaternion of norm ",
                    s.q_OH.norm(), ", expected 1 ± ", kUnitTolerance);
    FG_THROW_UNLESS(s.cluster >= -1 && s.cluster < num_clusters, "TaskMap: sample ", i,
                    " has cluster ", s.cluster, ", expected −1 … ", num_clusters - 1);
    if (s.cluster >= 0) ++members[s.cluster];
    FG_THROW_UNLESS(s.holds_at_roll >= -1 && s.holds_at_roll <= 1, "TaskMap: sample ", i,
                    " has holds_at_roll ", s.holds_at_roll, ", expected −1, 0 or 1");
    FG_THROW_UNLESS(s.holds_at_roll == -1 || roll.roll_rad > 0.0, "TaskMap: sample ", i,
                    " was roll-checked, but the map names no roll check");
    for (size_t j = 0; j < s.contacts.size(); ++j) {
      const GraspContact& c = s.contacts[j];
      FG_THROW_UNLESS(c.p_OC.allFinite() && c.n_O.allFinite() && std::isfinite(c.penetration_m),
                      "TaskMap: sample ", i, " contact ", j, " is not finite");
      FG_THROW_UNLESS(std::abs(c.n_O.norm() - 1.0) <= kUnitTolerance, "TaskMap: sample ", i,
                      " contact ", j, " has a normal of length ", c.n_O.norm());
      FG_THROW_UNLESS(c.penetration_m >= 0.0, "TaskMap: sample ", i, " contact ", j,
                      " has penetration ", c.penetration_m, " < 0");
    }
  }
  for (int k = 0; k < num_clusters; ++k) {
    const TaskMapCluster& c = clusters[k];
    FG_THROW_UNLESS(c.size >= 1 && c.size == members[k], "TaskMap: cluster ", k, " says size ",
                    c.size, " but ", members[k], " samples are labelled with it");
    FG_THROW_UNLESS(
        c.p_mean_OH.allFinite() && c.q_mean_OH.coeffs().allFinite() && IsUnit(c.q_mean_OH),
        "TaskMap: cluster ", k, " has a non-finite mean or a non-unit quaternion");
    for (const int member : {c.best_sample, c.medoid_sample}) {
      FG_THROW_UNLESS(member == -1 || (member >= 0 && member < static_cast<int>(samples.size()) &&
                                       samples[member].cluster == k),
                      "TaskMap: cluster ", k, " names sample ", member, ", not one of its members");
    }
  }
  TaskMap map;
  map.header_ = std::move(header);
  map.samples_ = std::move(samples);
  map.clusters_ = std::move(clusters);
  return map;
}

Eigen::MatrixXd TaskMap::PoseFeatures() const {
  Eigen::MatrixXd features(6, static_cast<Eigen::Index>(samples_.size()));
  for (size_t i = 0; i < samples_.size(); ++i) {
    features.col(static_cast<Eigen::Index>(i)) = samples_[i].PoseFeature();
  }
  return features;
}

bool TaskMap::operator==(const TaskMap& other) const {
  return header_.object_signature == other.header_.object_signature &&
         header_.hand_name == other.header_.hand_name &&
         header_.parameters == other.header_.parameters && samples_ == other.samples_ &&
         clusters_ == other.clusters_;
}

Eigen::MatrixXd TaskMap::ContactFeatures() const {
  Eigen::MatrixXd features(9, static_cast<Eigen::Index>(samples_.size()));
  const double kSqrt2 = std::sqrt(2.0);
  for (size_t i = 0; i < samples_.size(); ++i) {
    const std::vector<GraspContact>& contacts = samples_[i].contacts;
    FG_THROW_UNLESS(!contacts.empty(), "ContactFeatures: sample ", i, " has no contacts");
    Eigen::Vector3d p_mean_O = Eigen::Vector3d::Zero();
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // Σ n nᵀ
    for (const GraspContact& c : contacts) {
      p_mean_O += c.p_OC;
      scatter.noalias() += c.n_O * c.n_O.transpose();
    }
    p_mean_O /= static_cast<double>(contacts.size());
    // Eigenvalues ascending: column 0 is the direction least along any normal.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    const Eigen::Vector3d u = eigen.eigenvectors().col(0).normalized();
    auto column = features.col(static_cast<Eigen::Index>(i));
    column.head<3>() = p_mean_O;
    column.segment<3>(3) = u.cwiseProduct(u);
    column[6] = kSqrt2 * u.x() * u.y();
    column[7] = kSqrt2 * u.x() * u.z();
    column[8] = kSqrt2 * u.y() * u.z();
  }
  return features;
}

namespace {

// Labels the samples with the clusters of their features (k × N) and summarizes each cluster.
TaskMap ClusterFeatures(const TaskMap& map, const Eigen::MatrixXd& features,
                        const ClusteringOptions& options, ClusteringResult* result) {
  ClusteringResult clustering = ClusterPoints(features, options);

  std::vector<TaskMapSample> samples = map.samples();
  const int num_clusters = clustering.num_clusters();
  std::vector<TaskMapCluster> clusters(num_clusters);
  std::vector<Eigen::Matrix4d> scatter(num_clusters, Eigen::Matrix4d::Zero());
  std::vector<Eigen::Vector4d> first_q(num_clusters, Eigen::Vector4d::Zero());
  std::vector<double> best_quality(num_clusters, std::numeric_limits<double>::infinity());
  std::vector<double> medoid_distance(num_clusters, std::numeric_limits<double>::infinity());
  const Eigen::VectorXd w = options.weights.size() == features.rows()
                                ? options.weights
                                : Eigen::VectorXd::Ones(features.rows());
  for (size_t i = 0; i < samples.size(); ++i) {
    TaskMapSample& s = samples[i];
    const int k = clustering.labels[i];
    s.cluster = k;
    if (k < 0) continue;
    TaskMapCluster& c = clusters[k];
    ++c.size;
    c.p_mean_OH += s.p_OH;
    const Eigen::Vector4d q = s.q_OH.normalized().coeffs();
    scatter[k] += q * q.transpose();
    if (first_q[k].isZero()) first_q[k] = q;
    if (s.quality < best_quality[k]) {
      best_quality[k] = s.quality;
      c.best_sample = static_cast<int>(i);
    }
    const Eigen::VectorXd d = features.col(static_cast<Eigen::Index>(i)) - clustering.means[k];
    const double distance = d.cwiseProduct(d).dot(w);
    if (distance < medoid_distance[k]) {
      medoid_distance[k] = distance;
      c.medoid_sample = static_cast<int>(i);
    }
  }
  for (int k = 0; k < num_clusters; ++k) {
    TaskMapCluster& c = clusters[k];
    c.p_mean_OH /= c.size;
    // Mean rotation as the principal eigenvector of Σ q qᵀ (Markley et al. 2007), which is
    // blind to the sign ambiguity q ≡ −q; the sign is fixed toward the first member.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(scatter[k]);
    Eigen::Vector4d q = eigen.eigenvectors().col(3);
    if (q.dot(first_q[k]) < 0.0) q = -q;
    c.q_mean_OH = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
  }
  TaskMapHeader header = map.header();
  header.parameters.clustering = options;
  if (result != nullptr) *result = std::move(clustering);
  return TaskMap::Create(std::move(header), std::move(samples), std::move(clusters));
}

}  // namespace

TaskMap ClusterTaskMap(const TaskMap& map, const ClusteringOptions& options,
                       ClusteringResult* result, const Eigen::Vector3d& point_H,
                       const Eigen::Vector3d& axis_H) {
  FG_THROW_UNLESS(point_H.allFinite(), "the clustering's hand point is not finite");
  FG_THROW_UNLESS(axis_H.allFinite(), "the clustering's hand axis is not finite");
  Eigen::MatrixXd features = map.PoseFeatures();
  for (int i = 0; i < map.num_samples(); ++i) {
    const Eigen::Isometry3d X_OH = map.samples()[static_cast<size_t>(i)].X_OH();
    features.col(i).head<3>() = X_OH * point_H;
    if (axis_H.norm() > 0.0) {
      // The axis as a line: its sign fixed so that its largest component is positive.
      Eigen::Vector3d a = X_OH.linear() * axis_H.normalized();
      Eigen::Index k = 0;
      a.cwiseAbs().maxCoeff(&k);
      if (a[k] < 0.0) a = -a;
      features.col(i).tail<3>() = a;
    }
  }
  return ClusterFeatures(map, features, options, result);
}

TaskMap ClusterTaskMapByContacts(const TaskMap& map, const ClusteringOptions& options,
                                 ClusteringResult* result) {
  return ClusterFeatures(map, map.ContactFeatures(), options, result);
}

// -------------------------------------------------------------------------------------------
// Serialization.

std::uint32_t Crc32(std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char b : bytes) {
    c = kCrcTable[(c ^ static_cast<unsigned char>(b)) & 0xFFu] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFu;
}

const char* ToString(TaskMapStoreCode code) {
  switch (code) {
    case TaskMapStoreCode::kOk:
      return "ok";
    case TaskMapStoreCode::kNotFound:
      return "not_found";
    case TaskMapStoreCode::kIoError:
      return "io_error";
    case TaskMapStoreCode::kForeign:
      return "foreign";
    case TaskMapStoreCode::kUnsupportedVersion:
      return "unsupported_version";
    case TaskMapStoreCode::kTruncated:
      return "truncated";
    case TaskMapStoreCode::kChecksumMismatch:
      return "checksum_mismatch";
    case TaskMapStoreCode::kMalformed:
      return "malformed";
    case TaskMapStoreCode::kSignatureMismatch:
      return "signature_mismatch";
  }
  return "?";
}

std::string EncodeTaskMap(const TaskMap& map) {
  Writer payload;
  WritePayload(map, &payload);
  Writer file;
  file.bytes().append(kMagic.data(), kMagic.size());
  file.U32(kTaskMapFormatVersion);
  file.U32(0);  // reserved
  file.U64(payload.bytes().size());
  file.U32(Crc32(payload.bytes()));
  file.U32(Crc32(std::string_view(file.bytes()).substr(0, kHeaderCrcOffset)));
  FG_DEMAND(file.bytes().size() == kHeaderBytes);
  file.bytes() += payload.bytes();
  return std::move(file.bytes());
}

TaskMapLoadResult DecodeTaskMap(std::string_view bytes, const std::string& source) {
  TaskMapLoadResult result;
  auto fail = [&](TaskMapStoreCode code, const std::string& problem) {
    result.status = MakeStatus(code, source, internal::Concat(source, ": ", problem));
    return result;
  };
  const std::string_view magic(kMagic.data(), kMagic.size());
  if (bytes.size() < magic.size()) {
    if (magic.substr(0, bytes.size()) == bytes) {
      return fail(TaskMapStoreCode::kTruncated,
                  internal::Concat("only ", bytes.size(), " bytes, shorter than the magic"));
    }
    return fail(TaskMapStoreCode::kForeign, "not a task-map file (too short, wrong magic)");
  }
  if (bytes.substr(0, magic.size()) != magic) {
    return fail(TaskMapStoreCode::kForeign, "not a task-map file (wrong magic number)");
  }
  if (bytes.size() < kHeaderBytes) {
    return fail(TaskMapStoreCode::kTruncated,
                internal::Concat("only ", bytes.size(), " bytes, shorter than the ", kHeaderBytes,
                                 "-byte header"));
  }
  // The header's checksum first: a flipped bit in the version is corruption, not a version.
  const std::uint32_t header_crc = ReadU32At(bytes, kHeaderCrcOffset);
  if (Crc32(bytes.substr(0, kHeaderCrcOffset)) != header_crc) {
    return fail(TaskMapStoreCode::kChecksumMismatch, "header checksum mismatch (corrupt header)");
  }
  const std::uint32_t version = ReadU32At(bytes, 8);
  if (version != kTaskMapFormatVersion) {
    return fail(TaskMapStoreCode::kUnsupportedVersion,
                internal::Concat("format version ", version, ", this build reads version ",
                                 kTaskMapFormatVersion));
  }
  if (ReadU32At(bytes, 12) != 0) {
    return fail(TaskMapStoreCode::kMalformed, "reserved header field is not zero");
  }
  const std::uint64_t payload_length = ReadU64At(bytes, 16);
  const std::uint64_t available = bytes.size() - kHeaderBytes;
  if (available < payload_length) {
    return fail(TaskMapStoreCode::kTruncated,
                internal::Concat("payload has ", available, " of its ", payload_length,
                                 " bytes (truncated file)"));
  }
  if (available > payload_length) {
    return fail(
        TaskMapStoreCode::kMalformed,
        internal::Concat(available - payload_length, " bytes after the payload's declared end"));
  }
  const std::string_view payload = bytes.substr(kHeaderBytes);
  const std::uint32_t payload_crc = ReadU32At(bytes, 24);
  const std::uint32_t actual_crc = Crc32(payload);
  if (actual_crc != payload_crc) {
    return fail(TaskMapStoreCode::kChecksumMismatch,
                internal::Concat("payload checksum mismatch (corrupt file): stored ",
                                 Hex32(payload_crc), ", computed ", Hex32(actual_crc)));
  }
  try {
    Reader reader(payload);
    result.map = ReadPayload(&reader);
  } catch (const ParseError& e) {
    return fail(TaskMapStoreCode::kMalformed,
                internal::Concat("payload does not parse: ", e.what()));
  } catch (const InputError& e) {
    return fail(TaskMapStoreCode::kMalformed,
                internal::Concat("content fails validation: ", e.what()));
  }
  result.status = MakeStatus(TaskMapStoreCode::kOk, source, "");
  return result;
}

// -------------------------------------------------------------------------------------------
// TaskMapStore.

TaskMapStore::TaskMapStore(std::filesystem::path directory) : directory_(std::move(directory)) {
  FG_THROW_UNLESS(!directory_.empty(), "TaskMapStore: the directory path is empty");
}

std::filesystem::path TaskMapStore::PathFor(std::string_view signature, std::string_view hand_name) const {
  auto escaped = [](std::string_view text, size_t max_chars) {
    std::string name;
    for (const char c : text) {
      if (name.size() == max_chars) break;
      const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '_' || c == '-';
      name.push_back(keep ? c : '_');
    }
    return name;
  };
  std::string name = escaped(signature, kMaxPrefixChars);
  if (name.empty()) name = "map";
  const std::string hand = escaped(hand_name, kMaxHandPrefixChars);
  if (!hand.empty()) name += "-" + hand;
  // The pair hashed with its length, so ("ab", "c") and ("a", "bc") differ.
  const std::string key = std::to_string(signature.size()) + ":" + std::string(signature) + std::string(hand_name);
  char hash[17];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(Fnv1a64(key)));
  return directory_ / (name + "-" + hash + kFileExtension);
}

TaskMapStoreStatus TaskMapStore::Save(const TaskMap& map) const {
  const std::filesystem::path path = PathFor(map.object_signature(), map.hand_name());
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) {
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat("cannot create ", directory_.string(), ": ", ec.message()));
  }
  const std::string bytes = EncodeTaskMap(map);
  // The temp files of this map's saves that a crash left (older than ten minutes: no save
  // under way takes that long) are removed; each is as large as a map.
  {
    const std::string prefix = path.filename().string() + ".tmp-";
    const auto stale = std::filesystem::file_time_type::clock::now() - std::chrono::minutes(10);
    std::error_code list_error;
    for (std::filesystem::directory_iterator it(directory_, list_error), end; !list_error && it != end;
         it.increment(list_error)) {
      std::error_code e;
      if (it->path().filename().string().rfind(prefix, 0) == 0 && it->is_regular_file(e) &&
          std::filesystem::last_write_time(it->path(), e) < stale && !e) {
        std::filesystem::remove(it->path(), e);
      }
    }
  }

  // A fresh temp file in the same directory (so rename is atomic), never shared by two saves.
  std::filesystem::path temp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp = path;
    temp += internal::Concat(".tmp-", ::getpid(), "-", g_temp_counter.fetch_add(1));
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    const int error = errno;
    return MakeStatus(
        TaskMapStoreCode::kIoError, path,
        internal::Concat("cannot create a temp file for ", path.string(), ": ", ErrnoText(error)));
  }
  const bool written = WriteAll(fd, bytes) && ::fsync(fd) == 0;
  const int write_error = errno;
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    ::unlink(temp.c_str());
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat("cannot write ", temp.string(), ": ",
                                       ErrnoText(written ? errno : write_error)));
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return MakeStatus(TaskMapStoreCode::kIoError, path,
                      internal::Concat("cannot rename ", temp.string(), " to ", path.string(), ": ",
                                       ErrnoText(error)));
  }
  // Make the rename itself durable.
  const int dir_fd = ::open(directory_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return MakeStatus(TaskMapStoreCode::kOk, path, "");
}

TaskMapLoadResult TaskMapStore::Load(std::string_view signature, std::string_view hand_name) const {
  const std::filesystem::path path = PathFor(signature, hand_name);
  TaskMapLoadResult result;
  std::string bytes;
  result.status = ReadFile(path, &bytes);
  if (!result.status.ok()) return result;
  result = DecodeTaskMap(bytes, path.string());
  result.status.path = path;
  if (result.status.ok() &&
      (result.map->object_signature() != signature || result.map->hand_name() != hand_name)) {
    const std::string held = "'" + result.map->object_signature() + "' for hand '" + result.map->hand_name() + "'";
    result.map.reset();
    result.status = MakeStatus(TaskMapStoreCode::kSignatureMismatch, path,
                               internal::Concat(path.string(), ": holds the map of ", held,
                                                ", not of '", signature, "' for hand '", hand_name,
                                                "' (a file-name collision)"));
  }
  return result;
}

std::optional<TaskMap> TaskMapStore::Find(std::string_view signature, std::string_view hand_name) const {
  TaskMapLoadResult result = Load(signature, hand_name);
  return std::move(result.map);
}

std::vector<TaskMapStoreEntry> TaskMapStore::List(TaskMapStoreStatus* error) const {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(directory_, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::filesystem::path& p = it->path();
    if (p.extension() == kFileExtension) files.push_back(p);
  }
  if (error != nullptr) {
    // (A store no map was saved into yet has no directory: not an error.)
    *error = ec && ec != std::errc::no_such_file_or_directory
                 ? MakeStatus(TaskMapStoreCode::kIoError, directory_,
                              internal::Concat("cannot list ", directory_.string(), ": ", ec.message()))
                 : MakeStatus(TaskMapStoreCode::kOk, directory_, "");
  }
  std::sort(files.begin(), files.end());
  std::vector<TaskMapStoreEntry> entries;
  for (const std::filesystem::path& p : files) {
    TaskMapStoreEntry entry;
    std::string bytes;
    entry.status = ReadFile(p, &bytes);
    if (entry.status.ok()) {
      TaskMapLoadResult loaded = DecodeTaskMap(bytes, p.string());
      entry.status = loaded.status;
      entry.status.path = p;
      if (loaded.map &&
          PathFor(loaded.map->object_signature(), loaded.map->hand_name()).filename() != p.filename()) {
        entry.status = MakeStatus(
            TaskMapStoreCode::kSignatureMismatch, p,
            internal::Concat(p.string(), ": holds the map of signature '", loaded.map->object_signature(),
                             "' for hand '", loaded.map->hand_name(),
                             "', which belongs in another file (rebuild it to store it there)"));
      } else if (loaded.map) {
        entry.object_signature = loaded.map->object_signature();
        entry.hand_name = loaded.map->hand_name();
        entry.num_samples = loaded.map->num_samples();
        entry.num_clusters = loaded.map->num_clusters();
      }
    }
    entries.push_back(std::move(entry));
  }
  return entries;
}

}  // namespace fg::planning
