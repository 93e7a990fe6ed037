#pragma once
/// @file
/// Task maps (paper §II): a set of feasible pregrasp hand poses in the object frame, each with
/// its force-closure quality and contacts, clustered into qualitatively different regions; and
/// the on-disk store that caches them by object signature and hand.
///
/// A TaskMap is a copyable value with a validating factory. TaskMapStore saves it as one file
/// per object signature in a versioned binary format (magic, version, lengths, CRC-32 over the
/// header and over the payload), written atomically (temp file in the same directory, fsync,
/// rename, fsync of the directory), and reads it back only if every check passes: a corrupt,
/// truncated, foreign or wrong-version file is reported by a status naming the file and the
/// problem, never trusted.
///
/// File layout, all integers little-endian, doubles as IEEE-754 binary64 bit patterns:
///   header (32 bytes): magic "\x89FGTMAP\n" (8) | format version u32 | reserved u32 = 0 |
///                      payload length u64 | payload CRC-32 u32 | header CRC-32 u32 (bytes 0–27)
///   payload:           strings as u32 length + bytes, counts as u32 or u64, see task_map.cc.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fg/planning/clustering.h"
#include "fg/planning/grasp_quality.h"

namespace fg::planning {

/// The binary format this build writes and reads.
/// Version 2 stores the clustering's cut rule (ClusteringOptions::cut_at_largest_gap);
/// version 3 the roll checks (TaskMapRollCheck, TaskMapSample::holds_at_roll).
inline constexpr std::uint32_t kTaskMapFormatVersion = 3;

/// One sampled pregrasp: the hand pose H in the object frame O, its quality and contacts.
struct TaskMapSample {
  Eigen::Vector3d p_OH = Eigen::Vector3d::Zero();            ///< hand position in O [m]
  Eigen::Quaterniond q_OH = Eigen::Quaterniond::Identity();  ///< hand orientation R_OH, unit
  /// GraspQuality::quality: −ε < 0 for force closure, ≥ 0 otherwise (grasp_quality.h).
  double quality = 0.0;
  int cluster = -1;  ///< index into TaskMap::clusters(), −1 = outlier or not clustered
  std::vector<GraspContact> contacts;  ///< in O
  /// The map's roll check (TaskMapParameters::roll_check) of this grasp: 1 if the hand,
  /// closed again turned by ± the check's angle about the grasp axis, still makes force
  /// closure; 0 if not; −1 if not checked.
  int holds_at_roll = -1;

  /// X_OH: the hand in the object frame.
  Eigen::Isometry3d X_OH() const;
  /// 6-D pose feature [p_OH (m); rotation vector of R_OH (rad, angle in [0, π])], the space
  /// ClusterTaskMap works in. Discontinuous only at rotations by π.
  Eigen::Matrix<double, 6, 1> PoseFeature() const;
  /// 5-D task feature [p_OH; φ; θ]: the polar angles of the hand axis a_O = R_OH · axis_H,
  /// φ = atan2(a_y, a_x), θ = atan2(√(a_x² + a_y²), a_z) — the space of the paper's hand task
  /// (models::TaskElement::AxisPolar), where the proximity cost (18) compares poses.
  /// @throws InputError if axis_H is zero or not finite.
  Eigen::Matrix<double, 5, 1> TaskFeature(const Eigen::Vector3d& axis_H) const;

  bool operator==(const TaskMapSample& other) const;
  bool operator!=(const TaskMapSample& other) const { return !(*this == other); }
};

/// One cluster of a task map (paper §II-B, Fig. 2).
struct TaskMapCluster {
  int size = 0;                                                   ///< member samples, ≥ 1
  Eigen::Vector3d p_mean_OH = Eigen::Vector3d::Zero();            ///< mean hand position [m]
  Eigen::Quaterniond q_mean_OH = Eigen::Quaterniond::Identity();  ///< mean orientation, unit
  int best_sample = -1;    ///< member with the lowest (best) quality, −1 = not given
  int medoid_sample = -1;  ///< member nearest the cluster's mean feature, −1 = not given

  /// The cluster's mean pose, e.g. the IK target of the end-state comfort initialization.
  Eigen::Isometry3d X_OH() const;
  bool operator==(const TaskMapCluster& other) const;
  bool operator!=(const TaskMapCluster& other) const { return !(*this == other); }
};

/// How a map's grasps were checked for the free roll of the 5-D hand task (the planner's
/// TaskMapPlanOptions::roll_robustness_rad): each closed again from the palm pose turned by
/// ±roll_rad about axis_H through point_H (palm frame), with soft pads of torsional_friction_m.
struct TaskMapRollCheck {
  double roll_rad = 0.0;  ///< 0: no grasp was checked
  Eigen::Vector3d point_H = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_H = Eigen::Vector3d::UnitY();
  double torsional_friction_m = 0.0;
  bool operator==(const TaskMapRollCheck& other) const;
  bool operator!=(const TaskMapRollCheck& other) const { return !(*this == other); }
};

/// How a map was made: enough to rebuild it and to judge whether a cached one still fits.
struct TaskMapParameters {
  std::uint64_t seed = 0;          ///< sampler seed
  std::int64_t num_requested = 0;  ///< valid samples asked for, ≥ 0
  std::int64_t num_attempts = 0;   ///< samples drawn, valid or not, ≥ 0
  GraspQualityOptions quality;     ///< how the qualities were computed (friction, edges, …)
  ClusteringOptions clustering;    ///< how `clusters` were formed
  /// Named counters, e.g. rejections by reason ("collision_at_placement", "no_contact", …).
  std::vector<std::pair<std::string, std::int64_t>> counters;
  TaskMapRollCheck roll_check;  ///< how TaskMapSample::holds_at_roll was found

  bool operator==(const TaskMapParameters& other) const;
  bool operator!=(const TaskMapParameters& other) const { return !(*this == other); }
};

/// Whether two option sets give the same qualities / the same clusters (field by field).
bool SameOptions(const GraspQualityOptions& a, const GraspQualityOptions& b);
bool SameOptions(const ClusteringOptions& a, const ClusteringOptions& b);

/// What identifies a map: the object, the hand, and how it was built.
struct TaskMapHeader {
  std::string object_signature;  ///< any bytes, 1–1024 of them; the store's lookup key
  std::string hand_name;         ///< 1–256 bytes
  TaskMapParameters parameters;
};

class TaskMap {
 public:
  /// Validates and builds a map. Invariants: non-empty signature and hand name within their
  /// length limits; valid quality and clustering options; every sample finite with a unit
  /// quaternion (±1e-6), valid contacts and cluster index in [−1, clusters.size()); every
  /// cluster's size equal to the number of samples labelled with it, its mean finite with a
  /// unit quaternion, its best and medoid samples −1 or members of it; counters non-negative.
  /// @throws InputError naming the first violated invariant.
  static TaskMap Create(TaskMapHeader header, std::vector<TaskMapSample> samples,
                        std::vector<TaskMapCluster> clusters);

  std::uint32_t format_version() const { return kTaskMapFormatVersion; }
  const std::string& object_signature() const { return header_.object_signature; }
  const std::string& hand_name() const { return header_.hand_name; }
  const TaskMapParameters& parameters() const { return header_.parameters; }
  const TaskMapHeader& header() const { return header_; }
  const std::vector<TaskMapSample>& samples() const { return samples_; }
  const std::vector<TaskMapCluster>& clusters() const { return clusters_; }
  int num_samples() const { return static_cast<int>(samples_.size()); }
  int num_clusters() const { return static_cast<int>(clusters_.size()); }

  /// Samples' pose features as columns (6 × N), the input of ClusterPoints.
  Eigen::MatrixXd PoseFeatures() const;
  /// Samples' contact features as columns (9 × N): where the grasp touches and along which
  /// line, whatever the hand's orientation. Rows 0–2: the centroid of the sample's contacts
  /// in O [m]. Rows 3–8: the line u the contact normals leave free — the unit eigenvector of
  /// the smallest eigenvalue of Σ n nᵀ, on a bar the bar's axis — as the projector u uᵀ
  /// (diagonal xx, yy, zz, then xy, xz, yz times √2), so that the Euclidean distance of two
  /// lines is √2 sin of their angle, blind to u's sign.
  /// @throws InputError if a sample has no contacts.
  Eigen::MatrixXd ContactFeatures() const;

  bool operator==(const TaskMap& other) const;
  bool operator!=(const TaskMap& other) const { return !(*this == other); }

 private:
  TaskMap() = default;
  TaskMapHeader header_;
  std::vector<TaskMapSample> samples_;
  std::vector<TaskMapCluster> clusters_;
};

/// Clusters the map's samples on their PoseFeature (options.weights: 6 entries or empty), the
/// position taken at the hand point `point_H` (e.g. the grasp centre ahead of the palm, so
/// grasps around one part of the object lie close whatever side the hand comes from) and, if
/// `axis_H` is non-zero, the rotation vector replaced by that hand axis in O as a line (its
/// sign fixed so that its largest component is positive: a bar grasp's axis is the bar's
/// direction either way round), and
/// returns the map with every sample's label, the clusters (sizes, mean poses — the quaternion
/// mean is the principal eigenvector of Σ q qᵀ — best and medoid members) and
/// parameters().clustering = options. `result`, if non-null, receives the raw clustering.
/// @throws InputError as ClusterPoints.
TaskMap ClusterTaskMap(const TaskMap& map, const ClusteringOptions& options,
                       ClusteringResult* result = nullptr,
                       const Eigen::Vector3d& point_H = Eigen::Vector3d::Zero(),
                       const Eigen::Vector3d& axis_H = Eigen::Vector3d::Zero());

/// The same on the samples' ContactFeatures (options.weights: 9 entries or empty): grasps
/// grouped by where they touch the object and the line they hold, which for a sampler that
/// draws random hand orientations is what tells the parts of an object apart.
/// @throws InputError as ClusterPoints, or if a sample has no contacts.
TaskMap ClusterTaskMapByContacts(const TaskMap& map, const ClusteringOptions& options,
                                 ClusteringResult* result = nullptr);

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320; "123456789" → 0xCBF43926).
std::uint32_t Crc32(std::string_view bytes);

enum class TaskMapStoreCode {
  kOk,
  kNotFound,            ///< no file for the signature (a cache miss)
  kIoError,             ///< the file system refused (message has errno text)
  kForeign,             ///< not a task-map file: wrong magic
  kUnsupportedVersion,  ///< a task-map file of another format version
  kTruncated,           ///< shorter than its header or its length fields say
  kChecksumMismatch,    ///< header or payload CRC-32 wrong: corrupt
  kMalformed,           ///< checksums fine but the content does not parse or validate
  kSignatureMismatch,   ///< a valid map, but of another signature or hand (a file-name collision)
};
const char* ToString(TaskMapStoreCode code);

struct TaskMapStoreStatus {
  TaskMapStoreCode code = TaskMapStoreCode::kOk;
  std::string message;  ///< names the file and the problem
  std::filesystem::path path;
  bool ok() const { return code == TaskMapStoreCode::kOk; }
};

struct TaskMapLoadResult {
  TaskMapStoreStatus status;
  std::optional<TaskMap> map;  ///< set iff status.ok()
};

/// One file of the store as List() sees it.
struct TaskMapStoreEntry {
  TaskMapStoreStatus status;     ///< kOk or why the file cannot be trusted
  std::string object_signature;  ///< empty unless status.ok()
  std::string hand_name;
  int num_samples = 0;
  int num_clusters = 0;
};

/// The serialized file (header + payload) of a map.
std::string EncodeTaskMap(const TaskMap& map);
/// Parses and checks a serialized map; `source` names it in messages (e.g. the file path).
/// Never throws for bad bytes: every problem is a status.
TaskMapLoadResult DecodeTaskMap(std::string_view bytes, const std::string& source);

/// A directory of task maps, one file per object signature and hand (the maps of two hands for
/// one object are different maps). File names are derived from both by escaping (only
/// [A-Za-z0-9_-] kept, at most 40 characters of the signature and 24 of the hand) plus the
/// 64-bit FNV-1a hash of the pair, so no signature can name a path outside the directory; the
/// file stores both in full, and a load checks them. Const methods are thread-safe; concurrent
/// saves of one map (threads or processes) leave one complete file (the last rename wins).
class TaskMapStore {
 public:
  /// Does not touch the disk; Save creates the directory when needed.
  /// @throws InputError if `directory` is empty.
  explicit TaskMapStore(std::filesystem::path directory);

  const std::filesystem::path& directory() const { return directory_; }
  /// The file that holds (or would hold) the map of object `signature` for hand `hand_name`.
  std::filesystem::path PathFor(std::string_view signature, std::string_view hand_name) const;

  /// Writes the map atomically, replacing any file for its signature and hand (valid or not).
  TaskMapStoreStatus Save(const TaskMap& map) const;
  /// The map of `signature` for `hand_name`: kNotFound on a miss, another code if the file is
  /// not trustworthy.
  TaskMapLoadResult Load(std::string_view signature, std::string_view hand_name) const;
  /// That map if the store has a trustworthy one, else nullopt (use Load for why).
  std::optional<TaskMap> Find(std::string_view signature, std::string_view hand_name) const;
  /// Every task-map file of the directory (by file name), each checked as Load does; temp
  /// files of unfinished saves are skipped. A missing directory lists nothing.
  /// `error` (if given) receives kIoError naming the directory if it could not be read (the
  /// entries are then those read before), else kOk.
  std::vector<TaskMapStoreEntry> List(TaskMapStoreStatus* error = nullptr) const;

 private:
  std::filesystem::path directory_;
};

}  // namespace fg::planning
