#include "tidepile/local/checkpoint.hpp"

#include <fmt/format.h>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/local/local_artifact.hpp"
#include "tidepile/restart/restart_state.hpp"

namespace tidepile::local {

namespace {

using artifact::DType;
using Ids = IdVector;

Eigen::MatrixXd energy_matrix(const std::vector<EnergySample>& e) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(e.size()), energy_sample_fields);
  for (std::size_t k = 0; k < e.size(); ++k)
    m.row(static_cast<Eigen::Index>(k)) << e[k].time_s, e[k].forcing_time_s, e[k].kinetic_translational_J,
        e[k].kinetic_rotational_J, e[k].max_speed_m_s, e[k].planet_distance_m, e[k].energy_balance_J;
  return m;
}

std::vector<EnergySample> energy_samples(const Eigen::MatrixXd& m) {
  std::vector<EnergySample> e;
  for (Eigen::Index k = 0; k < m.rows(); ++k)
    e.push_back({m(k, 0), m(k, 1), m(k, 2), m(k, 3), m(k, 4), m(k, 5), m(k, 6)});
  return e;
}

}  // namespace

const artifact::Layout& checkpoint_layout() {
  static const artifact::Layout layout = [] {
    artifact::Layout l{"tidepile.local_checkpoint",
                       3,
                       "Exact checkpoint of a tidepile-local run (removed when the run completes)",
                       {restart::stamp_dataset()}};
    for (auto& spec : restart::state_datasets("/state")) l.datasets.push_back(std::move(spec));
    for (auto& spec : quiet_start_datasets()) l.datasets.push_back(std::move(spec));
    l.datasets.insert(
        l.datasets.end(),
        {{"/record/quiet_start",
          DType::f64,
          {4},
          "mixed",
          "QuietStartOutcome: time (s), kinetic energy (J), steps, grain-steps integrated"},
         {"/record/sleep",
          DType::f64,
          {6},
          "mixed",
          "SleepState: asleep (0/1), since (forcing time, s), slept steps, naps, pile quiet looks, moving grain-steps"},
         {"/record/grain_quiet_looks", DType::i64, {-1}, "1", "SleepState: per particle, quiet looks in a row"},
         {"/record/frozen", DType::i64, {-1}, "1", "SleepState: per particle, 1 when grain quiescence holds it"},
         {"/record/energy", DType::f64, {-1, energy_sample_fields}, "mixed", "EnergySample rows"},
         {"/record/snapshot_step", DType::i64, {-1}, "1", ""},
         {"/record/snapshot_time", DType::f64, {-1, 2}, "s", "simulation and forcing time"},
         {"/snapshots/*/position", DType::f64, {-1, 3}, "m", "", false},
         {"/snapshots/*/velocity", DType::f64, {-1, 3}, "m/s", "", false}});
    return artifact::with_rows(l, {{"/record/snapshot_step", "snapshots"}, {"/record/snapshot_time", "snapshots"}});
  }();
  return layout;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  artifact::Writer w(path, checkpoint_layout());
  restart::write_state(w, "/state", c.state);
  w.write("/record/quiet_start", outcome_vector(c.record.quiet));
  const SleepState& z = c.record.sleep;
  Eigen::VectorXd sleep(6);
  sleep << (z.asleep ? 1.0 : 0.0), z.asleep_since_forcing_time_s, static_cast<double>(z.slept_steps),
      static_cast<double>(z.naps), static_cast<double>(z.pile_quiet_looks), z.moving_grain_steps;
  w.write("/record/sleep", sleep);
  w.write("/record/grain_quiet_looks", to_id_vector(z.grain_quiet_looks));
  w.write("/record/frozen", to_id_vector(std::vector<std::int64_t>(z.frozen.begin(), z.frozen.end())));
  if (c.record.quiet_state) write_quiet_start(w, c.record.quiet, *c.record.quiet_state);
  w.write("/record/energy", energy_matrix(c.record.energy));
  Ids steps(static_cast<Eigen::Index>(c.record.snapshots.size()));
  Eigen::MatrixXd times(static_cast<Eigen::Index>(c.record.snapshots.size()), 2);
  for (std::size_t k = 0; k < c.record.snapshots.size(); ++k) {
    const Snapshot& snap = c.record.snapshots[k];
    steps(static_cast<Eigen::Index>(k)) = snap.step;
    times.row(static_cast<Eigen::Index>(k)) << snap.time_s, snap.forcing_time_s;
    w.write(fmt::format("/snapshots/{:06d}/position", k), snap.position_m);
    w.write(fmt::format("/snapshots/{:06d}/velocity", k), snap.velocity_m_s);
  }
  w.write("/record/snapshot_step", steps);
  w.write("/record/snapshot_time", times);
  restart::commit_checkpoint(w, c.stamp);
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const artifact::Reader r(path, checkpoint_layout());
  Checkpoint c;
  c.stamp = restart::read_stamp(r);
  c.state = restart::read_state(r, "/state");
  c.record.quiet = outcome_from(r.vector("/record/quiet_start"));
  const Eigen::VectorXd z = r.vector("/record/sleep");
  SleepState& sleep = c.record.sleep;
  sleep.asleep = z(0) != 0;
  sleep.asleep_since_forcing_time_s = z(1);
  sleep.slept_steps = static_cast<std::int64_t>(z(2));
  sleep.naps = static_cast<std::int64_t>(z(3));
  sleep.pile_quiet_looks = static_cast<std::int64_t>(z(4));
  sleep.moving_grain_steps = z(5);
  const auto quiet = r.vector<std::int64_t>("/record/grain_quiet_looks");
  sleep.grain_quiet_looks.assign(quiet.data(), quiet.data() + quiet.size());
  const auto frozen = r.vector<std::int64_t>("/record/frozen");
  for (Eigen::Index i = 0; i < frozen.size(); ++i) sleep.frozen.push_back(frozen(i) != 0 ? 1 : 0);
  if (has_quiet_start(r)) c.record.quiet_state = read_quiet_start(r).second;
  c.record.energy = energy_samples(r.matrix("/record/energy"));
  const auto steps = r.vector<std::int64_t>("/record/snapshot_step");
  const auto times = r.matrix("/record/snapshot_time");
  for (Eigen::Index k = 0; k < steps.size(); ++k)
    c.record.snapshots.push_back({steps(k), times(k, 0), times(k, 1),
                                  r.matrix(fmt::format("/snapshots/{:06d}/position", k)),
                                  r.matrix(fmt::format("/snapshots/{:06d}/velocity", k))});
  return c;
}

}  // namespace tidepile::local
