#pragma once
/// @file
/// Object signatures: a key made of the primitive type and its dimensions quantized at a
/// tolerance, by which the task-map store looks maps up. Two noisy views of one object should
/// give the same key, different objects different keys.
///
/// The rule:
///  1. Dimensions by type — box: its three edge lengths sorted ascending (a box is the same
///     object whichever face it stands on); cylinder: diameter, then height; sphere: diameter.
///  2. Each dimension x [m] goes to bucket q = round(x / b), b = SignatureOptions::bucket_m,
///     i.e. bucket q holds [(q − ½) b, (q + ½) b). The key prints q·b in millimetres:
///     "box:60x100x160@10mm", "cylinder:d70xh200@10mm", "sphere:d80@10mm".
///  3. Quantization has edges: an object whose dimension lies near (q + ½) b can fall either
///     way in two views. CandidateSignatures() therefore lists the key first and then the
///     keys with every dimension that lies within edge_margin_m of a bucket edge moved to the
///     neighbouring bucket (at most 2³ keys). Guarantee: if two estimates of one object differ
///     by less than edge_margin_m in every dimension, the key of one is among the candidates
///     of the other. A store looks up the key, then the other candidates.
///  4. Objects whose dimensions differ by more than b + edge_margin_m in some dimension (or
///     whose types differ, but for rule 5) never share a key or a candidate.
///  5. The primitive's choice has an edge too: an object that fits a cylinder (or sphere)
///     about as well as its box can be either in two views. An estimate whose choice was close
///     (ObjectEstimate::alternative: the curved residual within EstimateOptions::ambiguity_band
///     of the threshold) lists after its own candidates those of the other primitive. Its key
///     stays the chosen primitive's. Guarantee, as in rule 3: two views that choose differently
///     with curved-to-box residual ratios closer than the band's width both keep the other, so
///     the key of each is among the candidates of the other (dimensions permitting).
/// Choose b larger than twice the estimation error expected (a few millimetres at 1 m with a
/// Kinect-class sensor) and edge_margin_m about that error.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "fg/perception/object_estimate.h"

namespace fg::perception {

struct SignatureOptions {
  double bucket_m = 0.01;  ///< [m] quantization step of every dimension, in [0.001, 1]
  /// [m] a dimension this close to a bucket edge also lists the neighbouring bucket among
  /// the candidates; in [0, bucket_m / 2).
  double edge_margin_m = 0.004;
  bool IsValid(std::string* why) const;
};

struct ObjectSignature {
  PrimitiveType type = PrimitiveType::kBox;
  std::vector<int> buckets;  ///< one per dimension of the type, in key order
  std::string key;           ///< e.g. "box:60x100x160@10mm"
  std::uint64_t hash = 0;    ///< 64-bit FNV-1a of the key
};

/// The signature of a primitive of `type` with extent `size_m` (as Primitive::size_m: box
/// edges; cylinder (2r, 2r, h); sphere (2r, 2r, 2r)).
/// @throws InputError for invalid options or a size that is not finite and positive.
ObjectSignature ComputeSignature(PrimitiveType type, const Eigen::Vector3d& size_m,
                                 const SignatureOptions& options = {});
/// The signature of an estimate's primitive.
ObjectSignature ComputeSignature(const ObjectEstimate& estimate,
                                 const SignatureOptions& options = {});

/// The key first, then the keys with dimensions near a bucket edge moved across it (rule 3).
std::vector<std::string> CandidateSignatures(PrimitiveType type, const Eigen::Vector3d& size_m,
                                             const SignatureOptions& options = {});
/// The same candidates as whole signatures (their buckets: the dimensions each stands for;
/// their type: of an estimate, that of its primitive or of its alternative, rule 5).
std::vector<ObjectSignature> CandidateSignatureSet(PrimitiveType type, const Eigen::Vector3d& size_m,
                                                   const SignatureOptions& options = {});
std::vector<ObjectSignature> CandidateSignatureSet(const ObjectEstimate& estimate,
                                                   const SignatureOptions& options = {});
std::vector<std::string> CandidateSignatures(const ObjectEstimate& estimate,
                                             const SignatureOptions& options = {});

/// Whether two estimates name the same object: the key of either is a candidate of the other.
bool SignaturesMatch(const ObjectEstimate& a, const ObjectEstimate& b,
                     const SignatureOptions& options = {});

}  // namespace fg::perception
