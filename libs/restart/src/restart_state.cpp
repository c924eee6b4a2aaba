#include "tidepile/restart/restart_state.hpp"

namespace tidepile::restart {

using artifact::DType;

std::vector<artifact::DatasetSpec> state_datasets(const std::string& g) {
  std::vector<artifact::DatasetSpec> specs{
      {g + "/step", DType::i64, {1}, "1", "engine step"},
      {g + "/id", DType::i64, {-1}, "1", "particle ids in engine order"},
      {g + "/position", DType::f64, {-1, 3}, "m", ""},
      {g + "/velocity", DType::f64, {-1, 3}, "m/s", ""},
      {g + "/spin", DType::f64, {-1, 3}, "rad/s", ""},
      {g + "/contact_force", DType::f64, {-1, 3}, "N", "last evaluation"},
      {g + "/torque", DType::f64, {-1, 3}, "N m", "last evaluation"},
      {g + "/external_force", DType::f64, {-1, 3}, "N", "last evaluation"},
      {g + "/friction_torque", DType::f64, {-1, 3}, "N m", "rolling + twisting part"},
      {g + "/dissipated", DType::f64, {-1}, "J", "per-particle ledger"},
      {g + "/external_work", DType::f64, {-1}, "J", "per-particle ledger"},
      {g + "/pair_id_p", DType::i64, {-1}, "1", ""},
      {g + "/pair_id_q", DType::i64, {-1}, "1", ""},
      {g + "/pair_tangential_spring", DType::f64, {-1, 3}, "m", ""},
      {g + "/pair_rolling_spring", DType::f64, {-1, 3}, "rad", ""},
      {g + "/wall_index", DType::i64, {-1}, "1", ""},
      {g + "/wall_particle_id", DType::i64, {-1}, "1", ""},
      {g + "/wall_tangential_spring", DType::f64, {-1, 3}, "m", ""},
      {g + "/wall_rolling_spring", DType::f64, {-1, 3}, "rad", ""},
  };
  // One row per particle, per pair contact or per wall contact: the reader checks they agree.
  for (auto& spec : specs) {
    const std::string name = spec.path.substr(g.size() + 1);
    if (spec.shape[0] >= 0 || name == "friction_torque") continue;  // empty in a scene without rolling friction
    spec.rows = name.rfind("pair_", 0) == 0 ? "pairs" : name.rfind("wall_", 0) == 0 ? "wall_contacts" : "particles";
  }
  return specs;
}

void write_state(artifact::Writer& w, const std::string& g, const dem::RestartState& s) {
  w.write(g + "/step", IdVector::Constant(1, s.step));
  w.write(g + "/id", to_id_vector(s.id));
  w.write(g + "/position", s.position_m);
  w.write(g + "/velocity", s.velocity_m_s);
  w.write(g + "/spin", s.spin_rad_s);
  w.write(g + "/contact_force", s.contact_force_N);
  w.write(g + "/torque", s.torque_Nm);
  w.write(g + "/external_force", s.external_force_N);
  w.write(g + "/friction_torque", s.friction_torque_Nm);
  w.write(g + "/dissipated", s.dissipated_J);
  w.write(g + "/external_work", s.external_work_J);
  w.write(g + "/pair_id_p", to_id_vector(s.pair_id_p));
  w.write(g + "/pair_id_q", to_id_vector(s.pair_id_q));
  w.write(g + "/pair_tangential_spring", s.pair_tangential_spring_m);
  w.write(g + "/pair_rolling_spring", s.pair_rolling_spring_rad);
  w.write(g + "/wall_index", to_id_vector(s.wall_index));
  w.write(g + "/wall_particle_id", to_id_vector(s.wall_particle_id));
  w.write(g + "/wall_tangential_spring", s.wall_tangential_spring_m);
  w.write(g + "/wall_rolling_spring", s.wall_rolling_spring_rad);
}

dem::RestartState read_state(const artifact::Reader& r, const std::string& g) {
  dem::RestartState s;
  s.step = r.vector<std::int64_t>(g + "/step")(0);
  s.id = from_id_vector(r.vector<std::int64_t>(g + "/id"));
  s.position_m = r.matrix(g + "/position");
  s.velocity_m_s = r.matrix(g + "/velocity");
  s.spin_rad_s = r.matrix(g + "/spin");
  s.contact_force_N = r.matrix(g + "/contact_force");
  s.torque_Nm = r.matrix(g + "/torque");
  s.external_force_N = r.matrix(g + "/external_force");
  s.friction_torque_Nm = r.matrix(g + "/friction_torque");
  s.dissipated_J = r.vector(g + "/dissipated");
  s.external_work_J = r.vector(g + "/external_work");
  s.pair_id_p = from_id_vector(r.vector<std::int64_t>(g + "/pair_id_p"));
  s.pair_id_q = from_id_vector(r.vector<std::int64_t>(g + "/pair_id_q"));
  s.pair_tangential_spring_m = r.matrix(g + "/pair_tangential_spring");
  s.pair_rolling_spring_rad = r.matrix(g + "/pair_rolling_spring");
  s.wall_index = from_id_vector(r.vector<std::int64_t>(g + "/wall_index"));
  s.wall_particle_id = from_id_vector(r.vector<std::int64_t>(g + "/wall_particle_id"));
  s.wall_tangential_spring_m = r.matrix(g + "/wall_tangential_spring");
  s.wall_rolling_spring_rad = r.matrix(g + "/wall_rolling_spring");
  return s;
}

artifact::DatasetSpec stamp_dataset() {
  return {"/fingerprint", artifact::DType::str, {}, "", "resolved parameters and inputs' hashes of the run"};
}

void commit_checkpoint(artifact::Writer& w, const artifact::CheckpointStamp& stamp) {
  w.write_string("/fingerprint", stamp.fingerprint);
  w.commit(stamp.provenance);
}

artifact::CheckpointStamp read_stamp(const artifact::Reader& r) { return {r.string("/fingerprint"), r.provenance()}; }

std::filesystem::path checkpoint_path(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p += ".checkpoint.h5";
  return p;
}

}  // namespace tidepile::restart
