// The engine's restart state as artifact datasets (libs/restart): what a checkpoint writes is what it
// reads back, field by field, and a scene resumed from it goes on bit-identically to the scene that
// was never stopped (the second method: the uninterrupted run). Checkpoint naming and the stamp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/dem/force_terms.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/restart/restart_state.hpp"

namespace fs = std::filesystem;
using namespace tidepile;

namespace {

constexpr double radius_m = 0.01, density_kg_m3 = 2500, g_m_s2 = 1e-3;  // an asteroid's gravity, gravel's soft k_n

/// Two gravel spheres on a plane and a third dropped between them, with rolling springs (the
/// spring-dashpot-slider model): pair and wall contacts carry tangential and rolling history.
std::unique_ptr<dem::Simulation> heap() {
  dem::Particles p;
  p.add_with_density(1, Vec3(0, 0, radius_m), radius_m, density_kg_m3, 0, false);
  p.add_with_density(2, Vec3(2.0 * radius_m, 0, radius_m), radius_m, density_kg_m3, 0, false);
  p.add_with_density(3, Vec3(0.9 * radius_m, 0.1 * radius_m, 2.8 * radius_m), radius_m, density_kg_m3, 0, false);
  p.velocity_m_s[2] = Vec3(1e-3, -5e-4, 0);
  dem::SimulationConfig c;
  c.dt_s = 1e-3;  // t_c/24 at gravel's k_n
  c.skin_m = 1e-3;
  c.rolling_model = dem::RollingModel::spring_dashpot_slider;
  auto sim =
      std::make_unique<dem::Simulation>(std::move(p), std::vector<dem::Material>{dem::material_by_name("gravel")}, c);
  sim->add_wall(dem::PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim->add_force_term(std::make_unique<dem::UniformGravity>(Vec3(0, 0, -g_m_s2)));
  return sim;
}

/// A layout of a restart state alone (static: a Writer and a Reader keep a reference to theirs).
const artifact::Layout& layout() {
  static const artifact::Layout l = [] {
    artifact::Layout made{"tidepile.test_restart", 1, "a restart state alone", {restart::stamp_dataset()}};
    for (auto& spec : restart::state_datasets("/state")) made.datasets.push_back(std::move(spec));
    return made;
  }();
  return l;
}

class RestartState : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tidepile-restart-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void expect_rows_equal(const MatN3& a, const MatN3& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index c = 0; c < 3; ++c) EXPECT_EQ(a(i, c), b(i, c)) << what << " row " << i;
}

}  // namespace

TEST_F(RestartState, WhatIsWrittenIsReadBackAndTheResumedSceneGoesOnBitIdentically) {
  auto sim = heap();
  sim->step(20000);
  const dem::RestartState saved = sim->export_state();
  ASSERT_FALSE(saved.pair_id_p.empty()) << "the spheres touch: pair history to carry";
  ASSERT_FALSE(saved.wall_index.empty()) << "they rest on the plane: wall history to carry";
  ASSERT_GT(saved.pair_tangential_spring_m.norm(), 0.0);
  ASSERT_GT(saved.wall_rolling_spring_rad.norm(), 0.0);

  const fs::path file = dir_ / "state.h5";
  {
    artifact::Writer w(file, layout());
    restart::write_state(w, "/state", saved);
    restart::commit_checkpoint(w, {"fingerprint: heap", {"test", "", "a: 1\n", {{"in", "abc"}}, 12.5, 1, {}}});
  }
  const artifact::Reader r(file, layout());
  const dem::RestartState back = restart::read_state(r, "/state");
  EXPECT_EQ(back.step, saved.step);
  EXPECT_EQ(back.id, saved.id);
  for (const auto& [a, b, what] :
       {std::tuple{&back.position_m, &saved.position_m, "position"},
        std::tuple{&back.velocity_m_s, &saved.velocity_m_s, "velocity"},
        std::tuple{&back.spin_rad_s, &saved.spin_rad_s, "spin"},
        std::tuple{&back.contact_force_N, &saved.contact_force_N, "contact force"},
        std::tuple{&back.torque_Nm, &saved.torque_Nm, "torque"},
        std::tuple{&back.pair_tangential_spring_m, &saved.pair_tangential_spring_m, "pair spring"},
        std::tuple{&back.pair_rolling_spring_rad, &saved.pair_rolling_spring_rad, "pair rolling"},
        std::tuple{&back.wall_tangential_spring_m, &saved.wall_tangential_spring_m, "wall spring"},
        std::tuple{&back.wall_rolling_spring_rad, &saved.wall_rolling_spring_rad, "wall rolling"}})
    expect_rows_equal(*a, *b, what);
  EXPECT_EQ(back.pair_id_p, saved.pair_id_p);
  EXPECT_EQ(back.pair_id_q, saved.pair_id_q);
  EXPECT_EQ(back.wall_index, saved.wall_index);
  EXPECT_EQ(back.wall_particle_id, saved.wall_particle_id);
  EXPECT_EQ(back.dissipated_J, saved.dissipated_J);

  const artifact::CheckpointStamp stamp = restart::read_stamp(r);
  EXPECT_EQ(stamp.fingerprint, "fingerprint: heap");
  EXPECT_EQ(stamp.provenance.wall_time_s, 12.5);

  auto resumed = heap();
  resumed->import_state(back);
  sim->step(20000);
  resumed->step(20000);
  const dem::RestartState a = sim->export_state(), b = resumed->export_state();
  expect_rows_equal(b.position_m, a.position_m, "position after the resume");
  expect_rows_equal(b.spin_rad_s, a.spin_rad_s, "spin after the resume");
  expect_rows_equal(b.pair_tangential_spring_m, a.pair_tangential_spring_m, "pair spring after the resume");
  EXPECT_EQ(resumed->energies().balance(), sim->energies().balance());
}

TEST(CheckpointPath, IsTheOutputsNameWithCheckpointH5Appended) {
  EXPECT_EQ(restart::checkpoint_path("runs/local.h5"), fs::path("runs/local.h5.checkpoint.h5"));
}
