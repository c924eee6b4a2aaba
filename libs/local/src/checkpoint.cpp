#include "tidepile/local/checkpoint.hpp"

#include <fmt/format.h>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"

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
  static const artifact::Layout layout{
      "tidepile.local_checkpoint",
      1,
      "Exact checkpoint of a tidepile-local run (removed when the run completes)",
      {
          {"/fingerprint", DType::str, {}, "", "resolved parameters and inputs' hashes of the run"},
          {"/state/step", DType::i64, {1}, "1", "engine step"},
          {"/state/id", DType::i64, {-1}, "1", "particle ids in engine order"},
          {"/state/position", DType::f64, {-1, 3}, "m", ""},
          {"/state/velocity", DType::f64, {-1, 3}, "m/s", ""},
          {"/state/spin", DType::f64, {-1, 3}, "rad/s", ""},
          {"/state/contact_force", DType::f64, {-1, 3}, "N", "last evaluation"},
          {"/state/torque", DType::f64, {-1, 3}, "N m", "last evaluation"},
          {"/state/external_force", DType::f64, {-1, 3}, "N", "last evaluation"},
          {"/state/friction_torque", DType::f64, {-1, 3}, "N m", "rolling + twisting part"},
          {"/state/dissipated", DType::f64, {-1}, "J", "per-particle ledger"},
          {"/state/external_work", DType::f64, {-1}, "J", "per-particle ledger"},
          {"/state/pair_id_p", DType::i64, {-1}, "1", ""},
          {"/state/pair_id_q", DType::i64, {-1}, "1", ""},
          {"/state/pair_tangential_spring", DType::f64, {-1, 3}, "m", ""},
          {"/state/pair_rolling_spring", DType::f64, {-1, 3}, "rad", ""},
          {"/state/wall_index", DType::i64, {-1}, "1", ""},
          {"/state/wall_particle_id", DType::i64, {-1}, "1", ""},
          {"/state/wall_tangential_spring", DType::f64, {-1, 3}, "m", ""},
          {"/state/wall_rolling_spring", DType::f64, {-1, 3}, "rad", ""},
          {"/record/energy", DType::f64, {-1, energy_sample_fields}, "mixed", "EnergySample rows"},
          {"/record/snapshot_step", DType::i64, {-1}, "1", ""},
          {"/record/snapshot_time", DType::f64, {-1, 2}, "s", "simulation and forcing time"},
          {"/snapshots/*/position", DType::f64, {-1, 3}, "m", "", false},
          {"/snapshots/*/velocity", DType::f64, {-1, 3}, "m/s", "", false},
      }};
  return layout;
}

std::filesystem::path checkpoint_path(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p += ".checkpoint.h5";
  return p;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  const dem::RestartState& s = c.state;
  artifact::Writer w(path, checkpoint_layout());
  w.write_string("/fingerprint", c.fingerprint);
  w.write("/state/step", Ids::Constant(1, s.step));
  w.write("/state/id", to_id_vector(s.id));
  w.write("/state/position", s.position_m);
  w.write("/state/velocity", s.velocity_m_s);
  w.write("/state/spin", s.spin_rad_s);
  w.write("/state/contact_force", s.contact_force_N);
  w.write("/state/torque", s.torque_Nm);
  w.write("/state/external_force", s.external_force_N);
  w.write("/state/friction_torque", s.friction_torque_Nm);
  w.write("/state/dissipated", s.dissipated_J);
  w.write("/state/external_work", s.external_work_J);
  w.write("/state/pair_id_p", to_id_vector(s.pair_id_p));
  w.write("/state/pair_id_q", to_id_vector(s.pair_id_q));
  w.write("/state/pair_tangential_spring", s.pair_tangential_spring_m);
  w.write("/state/pair_rolling_spring", s.pair_rolling_spring_rad);
  w.write("/state/wall_index", to_id_vector(s.wall_index));
  w.write("/state/wall_particle_id", to_id_vector(s.wall_particle_id));
  w.write("/state/wall_tangential_spring", s.wall_tangential_spring_m);
  w.write("/state/wall_rolling_spring", s.wall_rolling_spring_rad);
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
  w.commit(artifact::Provenance{"tidepile-local", "", "", {}, 0.0, 1, {}});
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const artifact::Reader r(path, checkpoint_layout());
  Checkpoint c;
  c.fingerprint = r.string("/fingerprint");
  dem::RestartState& s = c.state;
  s.step = r.vector<std::int64_t>("/state/step")(0);
  s.id = from_id_vector(r.vector<std::int64_t>("/state/id"));
  s.position_m = r.matrix("/state/position");
  s.velocity_m_s = r.matrix("/state/velocity");
  s.spin_rad_s = r.matrix("/state/spin");
  s.contact_force_N = r.matrix("/state/contact_force");
  s.torque_Nm = r.matrix("/state/torque");
  s.external_force_N = r.matrix("/state/external_force");
  s.friction_torque_Nm = r.matrix("/state/friction_torque");
  s.dissipated_J = r.vector("/state/dissipated");
  s.external_work_J = r.vector("/state/external_work");
  s.pair_id_p = from_id_vector(r.vector<std::int64_t>("/state/pair_id_p"));
  s.pair_id_q = from_id_vector(r.vector<std::int64_t>("/state/pair_id_q"));
  s.pair_tangential_spring_m = r.matrix("/state/pair_tangential_spring");
  s.pair_rolling_spring_rad = r.matrix("/state/pair_rolling_spring");
  s.wall_index = from_id_vector(r.vector<std::int64_t>("/state/wall_index"));
  s.wall_particle_id = from_id_vector(r.vector<std::int64_t>("/state/wall_particle_id"));
  s.wall_tangential_spring_m = r.matrix("/state/wall_tangential_spring");
  s.wall_rolling_spring_rad = r.matrix("/state/wall_rolling_spring");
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
