#include "tidepile/granular/build_checkpoint.hpp"

#include <cstring>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/restart/restart_state.hpp"

namespace tidepile::granular {

namespace {

using artifact::DType;
constexpr int history_fields = 7;

Eigen::MatrixXd history_rows(const std::vector<HistorySample>& h) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(h.size()), history_fields);
  for (std::size_t k = 0; k < h.size(); ++k)
    m.row(static_cast<Eigen::Index>(k)) << h[k].time_s, h[k].kinetic_J, h[k].kinetic_translational_J,
        h[k].ledger_drift_J, h[k].dissipated_J, h[k].external_work_J, h[k].phase;
  return m;
}

std::vector<HistorySample> history_samples(const Eigen::MatrixXd& m) {
  std::vector<HistorySample> h;
  for (Eigen::Index k = 0; k < m.rows(); ++k)
    h.push_back({m(k, 0), m(k, 1), m(k, 2), m(k, 3), m(k, 4), m(k, 5), static_cast<int>(m(k, 6))});
  return h;
}

/// The generator's words keep their bits in the file's signed integers.
IdVector words(const std::array<std::uint64_t, 4>& state) {
  IdVector v(4);
  for (int k = 0; k < 4; ++k) std::memcpy(&v(k), &state[static_cast<std::size_t>(k)], sizeof(std::uint64_t));
  return v;
}

std::array<std::uint64_t, 4> state_of(const IdVector& v) {
  std::array<std::uint64_t, 4> state{};
  for (int k = 0; k < 4; ++k) std::memcpy(&state[static_cast<std::size_t>(k)], &v(k), sizeof(std::uint64_t));
  return state;
}

MatN3 rows_of(const std::vector<Vec3>& points) {
  MatN3 m(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t k = 0; k < points.size(); ++k) m.row(static_cast<Eigen::Index>(k)) = points[k].transpose();
  return m;
}

}  // namespace

const artifact::Layout& build_checkpoint_layout() {
  static const artifact::Layout layout = [] {
    artifact::Layout l{"tidepile.sandpile_checkpoint",
                       1,
                       "Exact checkpoint of a tidepile-sandpile build (removed when the build completes)",
                       {restart::stamp_dataset(),
                        {"/build/counts", DType::i64, {3}, "1", "phase (0 pour, 1 settle), next parked, in funnel"},
                        {"/build/jitter_state", DType::i64, {4}, "1", "xoshiro256** words of the site jitter"},
                        {"/build/release_sites", DType::f64, {-1, 3}, "m", "release sites, lifted with the funnel"},
                        {"/build/times",
                         DType::f64,
                         {4},
                         "mixed",
                         "outlet height [m], parking base [m], last progress [s], below since [s]"},
                        {"/build/ledger", DType::f64, {3}, "J", "stretch start, drift, rebuilds"},
                        {"/record/history", DType::f64, {-1, history_fields}, "mixed", "HistorySample rows"},
                        {"/record/pour_end", DType::str, {}, "", "how the pour ended (empty during it)"},
                        {"/record/counts", DType::i64, {3}, "1", "funnel lifts, released through funnel, releases"},
                        {"/record/values",
                         DType::f64,
                         {5},
                         "mixed",
                         "pour end time, last release time [s]; funnel removal, release, lift energy [J]"}}};
    for (auto& spec : restart::state_datasets("/state")) l.datasets.push_back(std::move(spec));
    return l;
  }();
  return layout;
}

void write_build_checkpoint(const std::filesystem::path& path, const BuildCheckpoint& k,
                            const artifact::CheckpointStamp& stamp) {
  artifact::Writer w(path, build_checkpoint_layout());
  restart::write_state(w, "/state", k.state);
  IdVector counts(3);
  counts << k.phase, static_cast<std::int64_t>(k.next_parked), static_cast<std::int64_t>(k.in_funnel);
  w.write("/build/counts", counts);
  w.write("/build/jitter_state", words(k.jitter_state));
  w.write("/build/release_sites", rows_of(k.release_sites_m));
  w.write("/build/times", Eigen::Vector4d(k.outlet_height_m, k.parking_base_m, k.last_progress_s, k.below_since_s));
  w.write("/build/ledger", Eigen::Vector3d(k.ledger_J[0], k.ledger_J[1], k.ledger_J[2]));
  const Sandpile& r = k.record;
  w.write("/record/history", history_rows(r.history));
  w.write_string("/record/pour_end", r.pour_end);
  IdVector record_counts(3);
  record_counts << static_cast<std::int64_t>(r.funnel_lifts), static_cast<std::int64_t>(r.released_through_funnel),
      static_cast<std::int64_t>(r.releases);
  w.write("/record/counts", record_counts);
  VecX values(5);
  values << r.pour_end_time_s, r.last_release_time_s, r.funnel_removal_energy_J, r.release_energy_J,
      r.funnel_lift_energy_J;
  w.write("/record/values", values);
  restart::commit_checkpoint(w, stamp);
}

std::pair<BuildCheckpoint, artifact::CheckpointStamp> read_build_checkpoint(const std::filesystem::path& path) {
  const artifact::Reader r(path, build_checkpoint_layout());
  BuildCheckpoint k;
  k.state = restart::read_state(r, "/state");
  const auto counts = r.vector<std::int64_t>("/build/counts");
  k.phase = static_cast<int>(counts(0));
  k.next_parked = static_cast<std::size_t>(counts(1));
  k.in_funnel = static_cast<std::size_t>(counts(2));
  k.jitter_state = state_of(r.vector<std::int64_t>("/build/jitter_state"));
  const MatN3 sites = r.matrix("/build/release_sites");
  for (Eigen::Index i = 0; i < sites.rows(); ++i) k.release_sites_m.emplace_back(sites.row(i).transpose());
  const VecX times = r.vector("/build/times");
  k.outlet_height_m = times(0), k.parking_base_m = times(1), k.last_progress_s = times(2), k.below_since_s = times(3);
  const VecX ledger = r.vector("/build/ledger");
  k.ledger_J = {ledger(0), ledger(1), ledger(2)};
  Sandpile& rec = k.record;
  rec.history = history_samples(r.matrix("/record/history"));
  rec.pour_end = r.string("/record/pour_end");
  const auto record_counts = r.vector<std::int64_t>("/record/counts");
  rec.funnel_lifts = static_cast<std::size_t>(record_counts(0));
  rec.released_through_funnel = static_cast<std::size_t>(record_counts(1));
  rec.releases = static_cast<std::size_t>(record_counts(2));
  const VecX values = r.vector("/record/values");
  rec.pour_end_time_s = values(0), rec.last_release_time_s = values(1), rec.funnel_removal_energy_J = values(2);
  rec.release_energy_J = values(3), rec.funnel_lift_energy_J = values(4);
  return {std::move(k), restart::read_stamp(r)};
}

}  // namespace tidepile::granular
