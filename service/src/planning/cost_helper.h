#pragma once
// A second thread for a rollout's cost terms. The dynamics of a rollout are one chain (each
// step needs the last), but the costs of a step need only its kinematics: while
// Rollout::Forward runs the chain, the helper evaluates the costs of the steps already done.
// One helper per process: a rollout that finds it taken (another plan on the other core has
// it) runs its costs itself. Waits spin for a few microseconds (a step of the chain), then
// sleep: on a machine whose cores are all busy the helper takes no time from the others.
// Internal to fg::planning.

namespace fg::planning::internal {

class CostHelper {
 public:
  /// A rollout's chain, counted for its scope (a Forward pass's whole).
  struct Chain {
    Chain();
    ~Chain();
    Chain(const Chain&) = delete;
    Chain& operator=(const Chain&) = delete;
  };
  /// The process's helper, claimed for the caller (a Chain), if it is free and — with
  /// `when_core_free` — has a core of its own: the machine has one more than the chains
  /// running in the process (two plans on a two-core machine run alone) and than the threads
  /// ready to run on it; else null. A claimed helper is freed by Join().
  static CostHelper* TryClaim(bool when_core_free);

  /// The chain's side. Start runs job() on the helper's thread (`job` must live until Join();
  /// nothing is allocated); Publish says the chain's progress has reached `progress` (from 0,
  /// rising; what a unit of progress is, chain and job agree on); StoppedEarly whether the job
  /// has ended before the chain's end (it found the chain need not go on, or threw); Join that
  /// no more progress comes: it waits for the job's end, frees the helper and rethrows what the
  /// job threw.
  template <class Job>
  void Start(Job& job) {
    Start([](void* j) { (*static_cast<Job*>(j))(); }, &job);
  }
  void Publish(int progress);
  bool StoppedEarly() const;
  void Join();

  /// The job's side: waits until the chain's progress has reached `progress` (true) or the
  /// chain has stopped short of it (false).
  bool WaitFor(int progress);

  CostHelper(const CostHelper&) = delete;
  CostHelper& operator=(const CostHelper&) = delete;

 private:
  CostHelper();
  void Start(void (*run)(void*), void* job);
  void Loop();

  struct State;
  State* state_;
};

}  // namespace fg::planning::internal
