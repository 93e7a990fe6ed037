#include "fg/perception/signature.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

// The dimensions of the key, in key order (see the rule in signature.h).
std::vector<double> KeyDimensions(PrimitiveType type, const Eigen::Vector3d& size_m) {
  switch (type) {
    case PrimitiveType::kBox: {
      std::vector<double> d = {size_m.x(), size_m.y(), size_m.z()};
      std::sort(d.begin(), d.end());
      return d;
    }
    case PrimitiveType::kCylinder:
      return {std::max(size_m.x(), size_m.y()), size_m.z()};
    case PrimitiveType::kSphere:
      return {size_m.x()};
  }
  return {};
}

std::string FormatKey(PrimitiveType type, const std::vector<int>& q, double bucket_m) {
  const double mm = bucket_m * 1000.0;
  auto label = [&](int bucket) {
    std::ostringstream s;
    s << std::llround(bucket * mm);
    return s.str();
  };
  std::ostringstream key;
  key << ToString(type) << ":";
  switch (type) {
    case PrimitiveType::kBox:
      key << label(q[0]) << "x" << label(q[1]) << "x" << label(q[2]);
      break;
    case PrimitiveType::kCylinder:
      key << "d" << label(q[0]) << "xh" << label(q[1]);
      break;
    case PrimitiveType::kSphere:
      key << "d" << label(q[0]);
      break;
  }
  key << "@" << std::llround(mm) << "mm";
  return key.str();
}

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void Check(const Eigen::Vector3d& size_m, const SignatureOptions& options) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "signature: ", why);
  FG_THROW_UNLESS(size_m.allFinite() && size_m.minCoeff() > 0.0,
                  "signature: the size must be finite and positive, got (", size_m.x(), ", ",
                  size_m.y(), ", ", size_m.z(), ")");
}

}  // namespace

bool SignatureOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(bucket_m >= 0.001 && bucket_m <= 1.0)) {
    return fail("signature.bucket_m must be in [0.001, 1] m, got " + std::to_string(bucket_m));
  }
  if (!(edge_margin_m >= 0.0 && edge_margin_m < 0.5 * bucket_m)) {
    return fail("signature.edge_margin_m must be in [0, bucket_m / 2), got " +
                std::to_string(edge_margin_m));
  }
  return true;
}

ObjectSignature ComputeSignature(PrimitiveType type, const Eigen::Vector3d& size_m,
                                 const SignatureOptions& options) {
  Check(size_m, options);
  ObjectSignature sig;
  sig.type = type;
  for (double d : KeyDimensions(type, size_m)) {
    sig.buckets.push_back(static_cast<int>(std::lround(d / options.bucket_m)));
  }
  sig.key = FormatKey(type, sig.buckets, options.bucket_m);
  sig.hash = Fnv1a(sig.key);
  return sig;
}

ObjectSignature ComputeSignature(const ObjectEstimate& estimate, const SignatureOptions& options) {
  return ComputeSignature(estimate.primitive.type, estimate.primitive.size_m, options);
}

std::vector<std::string> CandidateSignatures(PrimitiveType type, const Eigen::Vector3d& size_m,
                                             const SignatureOptions& options) {
  std::vector<std::string> keys;
  for (const ObjectSignature& s : CandidateSignatureSet(type, size_m, options)) keys.push_back(s.key);
  return keys;
}

std::vector<ObjectSignature> CandidateSignatureSet(PrimitiveType type, const Eigen::Vector3d& size_m,
                                                   const SignatureOptions& options) {
  Check(size_m, options);
  const std::vector<double> dims = KeyDimensions(type, size_m);
  // Per dimension: its bucket, and the neighbour across a bucket edge within the margin.
  std::vector<std::vector<int>> choices;
  for (double d : dims) {
    const double x = d / options.bucket_m;
    const int q = static_cast<int>(std::lround(x));
    std::vector<int> c = {q};
    const double margin = options.edge_margin_m / options.bucket_m;
    if (x - (q - 0.5) < margin) c.push_back(q - 1);  // near the lower edge
    if ((q + 0.5) - x < margin) c.push_back(q + 1);  // near the upper edge
    choices.push_back(c);
  }
  std::vector<std::vector<int>> combos = {{}};
  for (const std::vector<int>& c : choices) {
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& prefix : combos) {
      for (int q : c) {
        next.push_back(prefix);
        next.back().push_back(q);
      }
    }
    combos = std::move(next);
  }
  std::vector<ObjectSignature> out;
  for (const std::vector<int>& q : combos) {  // the first combination is the key itself
    ObjectSignature s;
    s.type = type;
    s.buckets = q;
    s.key = FormatKey(type, q, options.bucket_m);
    s.hash = Fnv1a(s.key);
    const bool seen = std::any_of(out.begin(), out.end(), [&](const ObjectSignature& o) { return o.key == s.key; });
    if (!seen) out.push_back(std::move(s));
  }
  return out;
}

std::vector<ObjectSignature> CandidateSignatureSet(const ObjectEstimate& estimate, const SignatureOptions& options) {
  std::vector<ObjectSignature> out = CandidateSignatureSet(estimate.primitive.type, estimate.primitive.size_m, options);
  if (estimate.alternative) {  // rule 5
    for (ObjectSignature& s : CandidateSignatureSet(estimate.alternative->type, estimate.alternative->size_m, options)) {
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<std::string> CandidateSignatures(const ObjectEstimate& estimate,
                                             const SignatureOptions& options) {
  std::vector<std::string> keys;
  for (const ObjectSignature& s : CandidateSignatureSet(estimate, options)) keys.push_back(s.key);
  return keys;
}

bool SignaturesMatch(const ObjectEstimate& a, const ObjectEstimate& b,
                     const SignatureOptions& options) {
  const std::string key_a = ComputeSignature(a, options).key;
  const std::string key_b = ComputeSignature(b, options).key;
  if (key_a == key_b) return true;
  const auto ca = CandidateSignatures(a, options);
  const auto cb = CandidateSignatures(b, options);
  return std::find(ca.begin(), ca.end(), key_b) != ca.end() ||
         std::find(cb.begin(), cb.end(), key_a) != cb.end();
}

}  // namespace fg::perception
