// Perception: a 640 × 480 simulated depth image (307,200 points) of the table with the basket,
// mug, box and cylinder, to the target's volume estimate and the obstacle OctoMap, single-
// threaded. Goal: median ≤ 100 ms. Each step's time is reported as a counter (ms per run) and
// as its share of the total (pct_*).
//
// Baseline in the same binary and run: the same pipeline with PCL's FLANN k-d tree answering
// the neighbour queries of outlier removal and clustering (NeighborSearch::kPcl) instead of
// nanoflann. Run with --benchmark_repetitions=10 --benchmark_report_aggregates_only=true for
// medians.

#include <benchmark/benchmark.h>

#include <string>

#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"
#include "fg/perception/depth_camera.h"
#include "fg/perception/perceive.h"

namespace {

using fg::perception::PerceptionOptions;
using fg::perception::PerceptionResult;
using fg::perception::PerceptionTimings;

// The tests' tabletop scene (tests/perception/sim_scene.h), rendered from the robot's side.
struct Scene {
  fg::models::KinematicModel model;
  fg::perception::PointCloud cloud;
  Eigen::Isometry3d X_WC;
  Eigen::Vector3d box_center_W;
};

const Scene& TabletopScene() {
  static const Scene* scene = [] {
    fg::models::ModelBuilder builder;
    fg::models::AddUrdf(fg::models::ModelPath("table"), {}, &builder);
    struct Placement {
      const char* name;
      double x, y, yaw;
    };
    for (const Placement& p :
         {Placement{"basket", -0.15, -0.15, -0.2}, Placement{"mug", -0.10, 0.20, 0.5},
          Placement{"box", 0.15, -0.20, 0.3}, Placement{"cylinder", 0.20, 0.15, 0.0}}) {
      fg::models::UrdfOptions options;
      options.parent_body = "table_top";
      options.prefix = std::string(p.name) + "_";
      options.X_PR =
          Eigen::Translation3d(p.x, p.y, 0.0) * Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ());
      fg::models::AddUrdf(fg::models::ModelPath(p.name), options, &builder);
    }
    auto* s = new Scene{std::move(builder).Build(), {}, {}, Eigen::Vector3d(0.15, -0.20, 0.68)};
    s->X_WC =
        fg::perception::LookAt(Eigen::Vector3d(0.9, 0.1, 1.3), Eigen::Vector3d(0.0, 0.0, 0.6));
    fg::models::KinematicState state(s->model);
    state.Update(Eigen::VectorXd::Zero(s->model.num_dofs()));
    s->cloud = fg::perception::DepthCamera(s->model).Render(state, s->X_WC);
    return s;
  }();
  return *scene;
}

void ReportSteps(benchmark::State& state, const PerceptionTimings& sum, int runs) {
  const double total = sum.total_ms;
  const std::pair<const char*, double> steps[] = {{"filter_crop", sum.filter_transform_crop_ms},
                                                  {"voxel", sum.voxel_ms},
                                                  {"outliers", sum.outliers_ms},
                                                  {"plane", sum.plane_ms},
                                                  {"clustering", sum.clustering_ms},
                                                  {"estimation", sum.estimation_ms},
                                                  {"octree", sum.octree_ms}};
  for (const auto& [name, ms] : steps) {
    state.counters[std::string(name) + "_ms"] = ms / runs;
    state.counters[std::string("pct_") + name] = total > 0.0 ? 100.0 * ms / total : 0.0;
  }
}

void Accumulate(const PerceptionTimings& t, PerceptionTimings* sum) {
  sum->filter_transform_crop_ms += t.filter_transform_crop_ms;
  sum->voxel_ms += t.voxel_ms;
  sum->outliers_ms += t.outliers_ms;
  sum->plane_ms += t.plane_ms;
  sum->clustering_ms += t.clustering_ms;
  sum->estimation_ms += t.estimation_ms;
  sum->octree_ms += t.octree_ms;
  sum->total_ms += t.total_ms;
}

void RunPerceive(benchmark::State& state, fg::perception::NeighborSearch search) {
  const Scene& scene = TabletopScene();
  PerceptionOptions options;
  options.target_hint_W = scene.box_center_W;
  options.neighbor_search = search;
  PerceptionTimings sum;
  int runs = 0;
  for (auto _ : state) {
    PerceptionResult r = fg::perception::Perceive(scene.cloud, scene.X_WC, options);
    if (!r.ok()) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    Accumulate(r.timings, &sum);
    ++runs;
    benchmark::DoNotOptimize(r);
  }
  if (runs > 0) ReportSteps(state, sum, runs);
  state.counters["points"] = static_cast<double>(scene.cloud.size());
}

void BM_Perceive(benchmark::State& state) {
  RunPerceive(state, fg::perception::NeighborSearch::kNanoflann);
}
BENCHMARK(BM_Perceive)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Perceive_PclNeighbors(benchmark::State& state) {
  RunPerceive(state, fg::perception::NeighborSearch::kPcl);
}
BENCHMARK(BM_Perceive_PclNeighbors)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// For scale: rendering the 640 × 480 image by ray casting (not part of the goal).
void BM_RenderDepthImage(benchmark::State& state) {
  const Scene& scene = TabletopScene();
  const fg::perception::DepthCamera camera(scene.model);
  fg::models::KinematicState kin(scene.model);
  kin.Update(Eigen::VectorXd::Zero(scene.model.num_dofs()));
  std::mt19937 rng(7);
  for (auto _ : state) {
    fg::perception::PointCloud cloud = camera.Render(kin, scene.X_WC, &rng);
    benchmark::DoNotOptimize(cloud);
  }
}
BENCHMARK(BM_RenderDepthImage)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
