#include "fg/models/urdf_loader.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>
#include <unordered_map>

#include "fg/models/error.h"

#ifndef FG_MODELS_DIR
#define FG_MODELS_DIR "models"
#endif
#ifndef FG_INSTALLED_MODELS_DIR
#define FG_INSTALLED_MODELS_DIR "/usr/local/share/fluentgrasp/models"
#endif

namespace fg::models {
namespace {

namespace fs = std::filesystem;

// urdfdom reports problems through console_bridge; collect them for our error message.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (++num_errors_ <= kShownErrors) errors_ += (errors_.empty() ? "" : "; ") + text;
    }
  }
  const std::string& messages() const { return messages_; }
  /// The first errors, and how many more there were.
  std::string errors() const {
    return num_errors_ <= kShownErrors ? errors_
                                       : errors_ + "; … (" + std::to_string(num_errors_ - kShownErrors) + " more)";
  }

 private:
  static constexpr int kShownErrors = 4;
  std::string messages_;
  std::string errors_;
  int num_errors_ = 0;
};

std::mutex& ConsoleMutex() {
  static std::mutex mutex;
  return mutex;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

std::vector<std::string> SplitPath(const char* value) {
  std::vector<std::string> out;
  if (value == nullptr) return out;
  std::stringstream in(value);
  std::string item;
  while (std::getline(in, item, ':')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Checks the document's structure with precise element names before urdfdom sees it:
// urdfdom's own messages are terse and some problems (a link with two parents) it accepts.
void CheckStructure(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    FG_THROW_UNLESS(false, source, ": malformed XML at line ", doc.ErrorLineNum(), ": ",
                    doc.ErrorStr());
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  FG_THROW_UNLESS(robot != nullptr, source, ": no <robot> element");
  std::set<std::string> links;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    FG_THROW_UNLESS(name != nullptr, source, ": <link> at line ", l->GetLineNum(),
                    " has no name");
    FG_THROW_UNLESS(links.insert(name).second, source, ": <link name=\"", name,
                    "\"> is defined twice (line ", l->GetLineNum(), ")");
  }
  FG_THROW_UNLESS(!links.empty(), source, ": <robot> has no <link>");
  // The tree is walked recursively when loaded: a bound far above any robot's link count.
  constexpr size_t kMaxLinks = 4096;
  FG_THROW_UNLESS(links.size() <= kMaxLinks, source, ": ", links.size(), " links, more than the ", kMaxLinks,
                  " fluentgrasp loads");
  static const std::set<std::string> kTypes = {"revolute", "continuous", "prismatic",
                                               "fixed",    "floating",   "planar"};
  std::unordered_map<std::string, std::string> parent_of;  // child link → joint name
  std::set<std::string> joints;
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    FG_THROW_UNLESS(name != nullptr, source, ": <joint> at line ", j->GetLineNum(),
                    " has no name");
    FG_THROW_UNLESS(joints.insert(name).second, source, ": <joint name=\"", name,
                    "\"> is defined twice");
    const char* type = j->Attribute("type");
    FG_THROW_UNLESS(type != nullptr, source, ": <joint name=\"", name, "\"> has no type");
    FG_THROW_UNLESS(kTypes.count(type) > 0, source, ": <joint name=\"", name,
                    "\"> has unknown type \"", type,
                    "\" (known: revolute, continuous, prismatic, fixed, floating, planar)");
    if (std::string(type) == "planar") {
      FG_THROW_UNLESS(false, source, ": <joint name=\"", name,
                      "\"> is planar, which fluentgrasp does not support");
    }
    const auto* parent = j->FirstChildElement("parent");
    const auto* child = j->FirstChildElement("child");
    FG_THROW_UNLESS(parent && parent->Attribute("link"), source, ": <joint name=\"", name,
                    "\"> has no <parent link=...>");
    FG_THROW_UNLESS(child && child->Attribute("link"), source, ": <joint name=\"", name,
                    "\"> has no <child link=...>");
    const std::string p = parent->Attribute("link"), c = child->Attribute("link");
    FG_THROW_UNLESS(links.count(p), source, ": <joint name=\"", name,
                    "\"> names parent link \"", p, "\", which does not exist");
    FG_THROW_UNLESS(links.count(c), source, ": <joint name=\"", name, "\"> names child link \"",
                    c, "\", which does not exist");
    FG_THROW_UNLESS(p != c, source, ": <joint name=\"", name, "\"> connects link \"", p,
                    "\" to itself");
    const auto [it, fresh] = parent_of.emplace(c, name);
    FG_THROW_UNLESS(fresh, source, ": link \"", c, "\" is the child of both <joint name=\"",
                    it->second, "\"> and <joint name=\"", name,
                    "\">: the links form a loop, not a tree");
  }
  std::vector<std::string> roots;
  for (const std::string& l : links) {
    if (!parent_of.count(l)) roots.push_back(l);
  }
  if (roots.size() != 1) {
    std::string list;
    for (const auto& r : roots) list += (list.empty() ? "\"" : ", \"") + r + "\"";
    FG_THROW_UNLESS(!roots.empty(), source,
                    ": no root link: every link has a parent, so the joints form a loop");
    FG_THROW_UNLESS(false, source, ": ", roots.size(), " root links (", list,
                    "): a URDF must be one connected tree");
  }
  // Follow parents from every link: a cycle would never reach the root. Each link is walked
  // once (those known to reach the root end a walk), so a long chain costs its length.
  std::unordered_map<std::string, std::string> parent_link_of;  // child link → parent link
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    parent_link_of[j->FirstChildElement("child")->Attribute("link")] = j->FirstChildElement("parent")->Attribute("link");
  }
  std::unordered_map<std::string, char> reaches_root;  // 1: on the walk now, 2: reaches the root
  for (const std::string& l : links) {
    std::vector<const std::string*> walk;
    const std::string* at = &l;
    for (;;) {
      const auto seen = reaches_root.find(*at);
      if (seen != reaches_root.end()) {
        FG_THROW_UNLESS(seen->second == 2, source, ": the joints above link \"", l, "\" form a loop");
        break;
      }
      reaches_root[*at] = 1;
      walk.push_back(at);
      const auto up = parent_link_of.find(*at);
      if (up == parent_link_of.end()) break;  // the root
      at = &up->second;
    }
    for (const std::string* w : walk) reaches_root[*w] = 2;
  }
}

class Loader {
 public:
  Loader(const std::string& source, const std::string& base_dir, const UrdfOptions& options,
         ModelBuilder* builder)
      : source_(source), base_dir_(base_dir), options_(options), builder_(builder) {}

  void Load(const std::string& xml) {
    CheckStructure(xml, source_);
    urdf::ModelInterfaceSharedPtr urdf;
    std::string messages, errors;
    {
      std::lock_guard<std::mutex> lock(ConsoleMutex());
      CapturingHandler handler;
      console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
      console_bridge::useOutputHandler(&handler);
      urdf = urdf::parseURDF(xml);
      console_bridge::useOutputHandler(previous);
      messages = handler.messages();
      errors = handler.errors();
    }
    FG_THROW_UNLESS(urdf != nullptr, source_, ": not a valid URDF: ",
                    messages.empty() ? "urdfdom rejected it" : messages);
    // urdfdom reports some elements it could not read (a mass "nan" or "heavy", a radius
    // beyond double's range) as errors yet returns the model without them: refused too, or the
    // link would load without its mass and shapes.
    FG_THROW_UNLESS(errors.empty(), source_, ": not a valid URDF: ", errors);
    urdf_ = urdf;
    const int parent = builder_->FindBody(options_.parent_body);
    FG_THROW_UNLESS(parent >= 0, source_, ": parent body \"", options_.parent_body,
                    "\" is not in the model");
    int attach = parent;
    Eigen::Isometry3d X_PR = options_.X_PR;
    if (options_.floating_base) {
      attach = builder_->AddFloatingBase(parent, options_.prefix, options_.X_PR);
      X_PR.setIdentity();
    }
    urdf::LinkConstSharedPtr root = urdf->getRoot();
    if (!options_.root_link.empty()) {
      root = urdf->getLink(options_.root_link);
      FG_THROW_UNLESS(root != nullptr, source_, ": no <link name=\"", options_.root_link,
                      "\"> to load the subtree of");
    }
    AddLink(*root, attach, nullptr, X_PR);
    ResolveMimics();
  }

 private:
  void AddLink(const urdf::Link& link, int parent, const urdf::Joint* joint,
               const Eigen::Isometry3d& X_PJ_root) {
    // The ROS convention of a root link "world" (no mass, no shapes) fixing the robot: it is the
    // model's world (or the body the URDF is attached to), its children hang from that.
    if (joint == nullptr && options_.prefix + link.name == builder_->body(parent).name && !link.inertial &&
        link.collision_array.empty()) {
      FG_THROW_UNLESS(X_PJ_root.isApprox(Eigen::Isometry3d::Identity()), source_, ": the root link \"", link.name,
                      "\" stands for the world, so the URDF cannot be placed elsewhere (its pose in the world is "
                      "its joints' origins)");
      for (const auto& child : link.child_links) AddLink(*child, parent, child->parent_joint.get(), X_PJ_root);
      return;
    }
    Body body;
    body.name = options_.prefix + link.name;
    FG_THROW_UNLESS(builder_->FindBody(body.name) < 0, source_, ": <link name=\"", link.name, "\"> is named like the body \"",
                    body.name, "\" the model already has (the world, or a scenario's table, object or camera): rename "
                    "it, or load the URDF with a prefix");
    body.parent = parent;
    Dof dof;
    if (joint == nullptr) {
      body.joint_name = body.name + "_root";
      body.X_PJ = X_PJ_root;
    } else {
      body.joint_name = options_.prefix + joint->name;
      body.X_PJ = ToIsometry(joint->parent_to_joint_origin_transform);
      body.axis_J << joint->axis.x, joint->axis.y, joint->axis.z;
      switch (joint->type) {
        case urdf::Joint::REVOLUTE: body.joint_type = JointType::kRevolute; break;
        case urdf::Joint::CONTINUOUS: body.joint_type = JointType::kContinuous; break;
        case urdf::Joint::PRISMATIC: body.joint_type = JointType::kPrismatic; break;
        case urdf::Joint::FIXED: body.joint_type = JointType::kFixed; break;
        case urdf::Joint::FLOATING: break;  // handled below
        default:
          FG_THROW_UNLESS(false, source_, ": <joint name=\"", joint->name,
                          "\"> has a type fluentgrasp does not support");
      }
      if (joint->type == urdf::Joint::FLOATING) {
        body.parent = builder_->AddFloatingBase(parent, body.joint_name + "_", body.X_PJ);
        body.X_PJ.setIdentity();
      }
      if (body.joint_type != JointType::kFixed) {
        FG_THROW_UNLESS(body.axis_J.allFinite() && body.axis_J.stableNorm() > 1e-9 &&
                            body.axis_J.cwiseAbs().maxCoeff() < 1e100,
                        source_, ": <joint name=\"", joint->name, "\"> has a zero, huge or non-finite <axis>");
        dof.name = body.joint_name;
        if (joint->limits) {
          dof.lower = joint->limits->lower;
          dof.upper = joint->limits->upper;
          dof.velocity = joint->limits->velocity;
          dof.effort = joint->limits->effort;
        }
        dof.limited = body.joint_type != JointType::kContinuous && joint->limits != nullptr;
        FG_THROW_UNLESS(!dof.limited || (std::abs(dof.lower) <= 1e6 && std::abs(dof.upper) <= 1e6), source_,
                        ": <joint name=\"", joint->name, "\"> has limits [", dof.lower, ", ", dof.upper,
                        "] beyond ±1e6 (a joint without limits is continuous)");
        FG_THROW_UNLESS(!dof.limited || dof.lower <= dof.upper, source_, ": <joint name=\"",
                        joint->name, "\"> has lower limit ", dof.lower, " above upper limit ",
                        dof.upper);
        if (joint->mimic) {
          // Resolved after the whole tree is in: give it a placeholder coordinate now.
          mimics_.push_back({body.name, options_.prefix + joint->mimic->joint_name,
                             joint->mimic->multiplier, joint->mimic->offset, joint->name,
                             body.joint_name});
          body.dof = ModelBuilder::kDeferredDof;
        }
      }
    }
    if (link.inertial) {
      const urdf::Inertial& in = *link.inertial;
      body.mass = in.mass;
      FG_THROW_UNLESS(std::isfinite(in.mass) && in.mass >= 0.0, source_, ": <link name=\"",
                      link.name, "\"> has invalid mass ", in.mass);
      const Eigen::Isometry3d X_BI = ToIsometry(in.origin);
      body.com_B = X_BI.translation();
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      FG_THROW_UNLESS(I.allFinite(), source_, ": <link name=\"", link.name,
                      "\"> has a non-finite inertia");
      body.inertia_B = X_BI.linear() * I * X_BI.linear().transpose();
    }
    for (const auto& collision : link.collision_array) {
      body.collision.push_back(MakeShape(link, *collision));
    }
    const int index = builder_->AddBody(body, dof);
    for (const auto& child : link.child_links) {
      AddLink(*child, index, child->parent_joint.get(), Eigen::Isometry3d::Identity());
    }
  }


  Shape MakeShape(const urdf::Link& link, const urdf::Collision& collision) {
    const Eigen::Isometry3d X_BS = ToIsometry(collision.origin);
    FG_THROW_UNLESS(collision.geometry != nullptr, source_, ": <link name=\"", link.name,
                    "\"> has a <collision> without geometry");
    const urdf::Geometry& g = *collision.geometry;
    Shape shape;
    switch (g.type) {
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        CheckPositive(link, "sphere radius", s.radius);
        shape = Shape::Sphere(s.radius, X_BS);
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        CheckPositive(link, "box size x", b.dim.x);
        CheckPositive(link, "box size y", b.dim.y);
        CheckPositive(link, "box size z", b.dim.z);
        shape = Shape::Box(Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z), X_BS);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        CheckPositive(link, "cylinder radius", c.radius);
        CheckPositive(link, "cylinder length", c.length);
        const bool capsule = collision.name.rfind("capsule", 0) == 0;
        shape = capsule ? Shape::Capsule(c.radius, c.length, X_BS)
                        : Shape::Cylinder(c.radius, c.length, X_BS);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        shape.type = ShapeType::kMesh;
        shape.X_BS = X_BS;
        if (options_.load_meshes) {
          shape.mesh = LoadMesh(link, m.filename, Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z));
        }
        break;
      }
    }
    shape.name = collision.name.empty() ? options_.prefix + link.name : collision.name;
    return shape;
  }

  void CheckPositive(const urdf::Link& link, const char* what, double value) {
    FG_THROW_UNLESS(std::isfinite(value) && value > 0.0, source_, ": <link name=\"", link.name,
                    "\"> has a collision ", what, " of ", value, " (must be > 0)");
  }

  std::string ResolveUri(const urdf::Link& link, const std::string& uri) {
    auto fail = [&](const std::string& why) {
      FG_THROW_UNLESS(false, source_, ": <link name=\"", link.name, "\"> mesh \"", uri, "\": ",
                      why);
    };
    const std::string kPackage = "package://", kFile = "file://";
    if (uri.rfind(kPackage, 0) == 0) {
      const std::string rest = uri.substr(kPackage.size());
      const size_t slash = rest.find('/');
      if (slash == std::string::npos) fail("package URI without a path");
      const std::string package = rest.substr(0, slash), path = rest.substr(slash + 1);
      const auto mapped = options_.package_dirs.find(package);
      std::vector<std::string> tried;
      if (mapped != options_.package_dirs.end()) {
        const fs::path candidate = fs::path(mapped->second) / path;
        if (fs::exists(candidate)) return candidate.string();
        tried.push_back(candidate.string());
      }
      std::vector<std::string> dirs = options_.package_search_path;
      for (const char* var : {"FG_PACKAGE_PATH", "ROS_PACKAGE_PATH"}) {
        for (std::string& d : SplitPath(std::getenv(var))) dirs.push_back(std::move(d));
      }
      for (const std::string& d : dirs) {
        const fs::path candidate = fs::path(d) / package / path;
        if (fs::exists(candidate)) return candidate.string();
        tried.push_back(candidate.string());
      }
      std::string list;
      for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
      fail("file not found (package \"" + package + "\"; tried: " +
           (list.empty() ? std::string("no package directory configured") : list) + ")");
    }
    fs::path path = uri.rfind(kFile, 0) == 0 ? fs::path(uri.substr(kFile.size())) : fs::path(uri);
    if (path.is_relative()) path = fs::path(base_dir_) / path;
    if (!fs::exists(path)) fail("file not found: " + path.string());
    return path.string();
  }

  std::shared_ptr<const TriangleMesh> LoadMesh(const urdf::Link& link, const std::string& uri,
                                               const Eigen::Vector3d& scale) {
    const std::string path = ResolveUri(link, uri);
    FG_THROW_UNLESS(scale.allFinite() && scale.cwiseAbs().minCoeff() > 1e-9 && scale.cwiseAbs().maxCoeff() <= 1e3, source_,
                    ": <link name=\"", link.name, "\"> mesh \"", uri, "\" has scale (", scale.x(), ", ", scale.y(), ", ",
                    scale.z(), "): each factor must be nonzero and within ±1000");
    const std::string key = path + "|" + std::to_string(scale.x()) + "," +
                            std::to_string(scale.y()) + "," + std::to_string(scale.z());
    const auto cached = meshes_.find(key);
    if (cached != meshes_.end()) return cached->second;
    const std::string why = UnreadableFileReason(path);
    FG_THROW_UNLESS(why.empty(), source_, ": <link name=\"", link.name, "\"> mesh \"", uri, "\" (", path,
                    ") cannot be read: ", why);
    Assimp::Importer importer;
    // URDF meshes are in the link frame as written: no COLLADA up-axis rotation.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
    const aiScene* scene = importer.ReadFile(
        path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
    FG_THROW_UNLESS(scene != nullptr && scene->mRootNode != nullptr, source_, ": <link name=\"",
                    link.name, "\"> mesh \"", uri, "\" (", path,
                    ") cannot be read: ", importer.GetErrorString());
    auto mesh = std::make_shared<TriangleMesh>();
    mesh->source = path;
    std::function<void(const aiNode*, const aiMatrix4x4&)> visit =
        [&](const aiNode* node, const aiMatrix4x4& parent) {
          const aiMatrix4x4 T = parent * node->mTransformation;
          for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            const aiMesh* m = scene->mMeshes[node->mMeshes[i]];
            const int base = static_cast<int>(mesh->vertices.size());
            for (unsigned v = 0; v < m->mNumVertices; ++v) {
              const aiVector3D p = T * m->mVertices[v];
              mesh->vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
            }
            for (unsigned f = 0; f < m->mNumFaces; ++f) {
              const aiFace& face = m->mFaces[f];
              if (face.mNumIndices != 3) continue;  // points and lines carry no volume
              mesh->triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1],
                                           base + face.mIndices[2]);
            }
          }
          for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T);
        };
    visit(scene->mRootNode, aiMatrix4x4());
    for (size_t v = 0; v < mesh->vertices.size(); ++v) {
      FG_THROW_UNLESS(mesh->vertices[v].allFinite(), source_, ": <link name=\"", link.name, "\"> mesh \"", uri, "\" (",
                      path, ") has vertex ", v, " that is not finite");
    }
    FG_THROW_UNLESS(!mesh->triangles.empty(), source_, ": <link name=\"", link.name,
                    "\"> mesh \"", uri, "\" (", path, ") has no triangles");
    meshes_[key] = mesh;
    return mesh;
  }

  // Mimic joints were added without a coordinate; bind each to its master's, following
  // chains (a mimic of a mimic) and rejecting missing masters and mimic cycles.
  void ResolveMimics() {
    std::vector<bool> done(mimics_.size(), false);
    size_t remaining = mimics_.size();
    while (remaining > 0) {
      bool progress = false;
      for (size_t i = 0; i < mimics_.size(); ++i) {
        if (done[i]) continue;
        const Mimic& m = mimics_[i];
        int dof = builder_->FindDof(m.master);
        double multiplier = m.multiplier, offset = m.offset;
        if (dof < 0) {
          // The master may itself be a mimic that is already bound.
          const int master_body = FindMimicBody(m.master);
          if (master_body < 0) {
            FG_THROW_UNLESS(false, source_, ": <joint name=\"", m.joint, "\"> mimics joint \"",
                            m.master.substr(options_.prefix.size()),
                            "\", which does not exist or is fixed");
          }
          const Body& master = builder_->body(master_body);
          if (master.dof < 0) continue;  // not bound yet
          dof = master.dof;
          offset = m.multiplier * master.offset + m.offset;
          multiplier = m.multiplier * master.multiplier;
        }
        builder_->BindMimic(builder_->FindBody(m.body), dof, multiplier, offset);
        done[i] = true;
        --remaining;
        progress = true;
      }
      FG_THROW_UNLESS(progress, source_, ": <mimic> joints form a cycle");
    }
  }

  int FindMimicBody(const std::string& joint) const {
    for (const Mimic& m : mimics_) {
      if (m.joint_full == joint) return builder_->FindBody(m.body);
    }
    return -1;
  }

  struct Mimic {
    std::string body;        // the mimicking joint's child body (prefixed)
    std::string master;      // the mimicked joint (prefixed)
    double multiplier;
    double offset;
    std::string joint;       // the mimicking joint, as in the file
    std::string joint_full;  // … prefixed
  };

  std::string source_;
  std::string base_dir_;
  const UrdfOptions& options_;
  ModelBuilder* builder_;
  urdf::ModelInterfaceSharedPtr urdf_;
  std::vector<Mimic> mimics_;
  std::unordered_map<std::string, std::shared_ptr<const TriangleMesh>> meshes_;
};

std::string ReadFile(const std::string& path) {
  FG_THROW_UNLESS(fs::exists(path), path, ": no such file");
  FG_THROW_UNLESS(!fs::is_directory(path), path, ": is a directory, not a URDF file");
  const std::string why = UnreadableFileReason(path);
  FG_THROW_UNLESS(why.empty(), path, ": cannot be read as a URDF file: ", why);
  std::ifstream in(path, std::ios::binary);
  FG_THROW_UNLESS(in.good(), path, ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void AddUrdfString(const std::string& xml, const std::string& source_name,
                   const std::string& base_dir, const UrdfOptions& options,
                   ModelBuilder* builder) {
  FG_DEMAND(builder != nullptr);
  Loader(source_name, base_dir, options, builder).Load(xml);
}

void AddUrdf(const std::string& path, const UrdfOptions& options, ModelBuilder* builder) {
  const std::string xml = ReadFile(path);
  AddUrdfString(xml, path, fs::path(path).parent_path().string(), options, builder);
}

KinematicModel LoadUrdf(const std::string& path, const UrdfOptions& options) {
  ModelBuilder builder;
  AddUrdf(path, options, &builder);
  return std::move(builder).Build();
}

std::string ModelsDirectory() {
  const char* env = std::getenv("FG_MODELS_DIR");
  if (env != nullptr && *env != '\0') return env;
  // The build's source tree; an installed build run where that tree is gone: the copy
  // installed beside the executable (<prefix>/bin/../share/fluentgrasp/models), else the
  // install prefix's it was configured with.
  std::error_code ec;
  if (fs::is_directory(fs::path(FG_MODELS_DIR) / "urdf", ec)) return FG_MODELS_DIR;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path() / "share" / "fluentgrasp" / "models";
    if (fs::is_directory(beside / "urdf", ec)) return beside.string();
  }
  if (fs::is_directory(fs::path(FG_INSTALLED_MODELS_DIR) / "urdf", ec)) return FG_INSTALLED_MODELS_DIR;
  return FG_MODELS_DIR;  // (its "no such file" names where the models were looked for)
}

std::vector<std::string> ModelNames() {
  return {"humanoid", "arm7", "table", "basket", "mug", "box", "cylinder"};
}

std::string ModelPath(const std::string& name) {
  std::string known;
  for (const std::string& n : ModelNames()) {
    if (n == name) return (fs::path(ModelsDirectory()) / "urdf" / (name + ".urdf")).string();
    known += (known.empty() ? "" : ", ") + n;
  }
  FG_THROW_UNLESS(false, "unknown model \"", name, "\" (known: ", known, ")");
  return {};
}

}  // namespace fg::models
