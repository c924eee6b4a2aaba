#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/artifact/xdmf.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/json.hpp"
#include "tidepile/core/vec.hpp"

using namespace tidepile;
using namespace tidepile::artifact;
namespace fs = std::filesystem;

namespace {

const Layout& demo_layout() {
  static const Layout layout{"tidepile.test",
                             3,
                             "layout used by the artifact tests",
                             {
                                 {"/particles/position", DType::f64, {-1, 3}, "m", "centres"},
                                 {"/particles/id", DType::i32, {-1}, "1", "stable ids"},
                                 {"/particles/fixed", DType::u8, {-1}, "1", "1 = never moves"},
                                 {"/series/kinetic_energy", DType::f32, {-1}, "J", "kinetic energy", true, true},
                                 {"/summary/gravity", DType::f64, {}, "m/s^2", "gravity"},
                                 {"/summary/note", DType::str, {}, "", "free text"},
                                 {"/summary/labels", DType::str, {-1}, "", "one label per particle"},
                                 {"/snapshots/*/position", DType::f64, {-1, 3}, "m", "snapshot positions", false},
                                 {"/optional/extra", DType::f64, {-1}, "1", "optional", false},
                             }};
  return layout;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("tidepile-artifact-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

Provenance demo_provenance(double wall_time = 1.5, int threads = 1) {
  return {"tidepile-test",
          "",
          "gravity: 1.0e-4  # m/s^2\n",
          {{"sandpile", "abc123"}},
          wall_time,
          threads,
          {{"energy_balance_relative", 2.5e-9, "1", "energy balance error / injected energy"}}};
}

MatN3 demo_positions(double shift = 0.0) {
  MatN3 p(4, 3);
  p << 0, 0, 0, 1, 2, 3, 4, 5, 6.25, -1, -2, 1e-300 + shift;
  return p;
}

void write_demo(const fs::path& path, double shift = 0.0, double wall_time = 1.5, int threads = 1) {
  Writer w(path, demo_layout());
  w.write("/particles/position", demo_positions(shift));
  w.write("/particles/id", Eigen::VectorXi::LinSpaced(4, 10, 13).eval());
  w.write("/particles/fixed", Eigen::Matrix<std::uint8_t, -1, 1>::Constant(4, 1).eval());
  Eigen::VectorXf ke = Eigen::VectorXf::LinSpaced(5000, 0.0f, 1.0f);
  w.write("/series/kinetic_energy", ke);
  w.write_scalar("/summary/gravity", 1e-4);
  w.write_string("/summary/note", "ünïcode ok");
  w.write_strings("/summary/labels", {"a", "", "p_y", "lat:10"});
  w.write("/snapshots/000001/position", demo_positions());
  w.write_attribute("/snapshots/000001", "time_s", 12.5);
  w.commit(demo_provenance(wall_time, threads));
}

std::string message_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(Artifact, RoundTripKeepsValuesShapesAttributesAndProvenance) {
  TempDir dir;
  const fs::path file = dir.path / "demo.h5";
  write_demo(file);
  Reader r(file, demo_layout());
  EXPECT_EQ(r.matrix("/particles/position"), demo_positions());
  EXPECT_EQ(r.vector<std::int32_t>("/particles/id"), Eigen::VectorXi::LinSpaced(4, 10, 13));
  EXPECT_EQ(r.vector<std::uint8_t>("/particles/fixed")(2), 1);
  EXPECT_EQ(r.vector<float>("/series/kinetic_energy").size(), 5000);
  EXPECT_FLOAT_EQ(r.vector<float>("/series/kinetic_energy")(4999), 1.0f);
  EXPECT_EQ(r.scalar("/summary/gravity"), 1e-4);
  EXPECT_EQ(r.string("/summary/note"), "ünïcode ok");
  EXPECT_EQ(r.strings("/summary/labels"), (std::vector<std::string>{"a", "", "p_y", "lat:10"}));
  EXPECT_EQ(r.attribute_string("/particles/position", "unit"), "m");
  EXPECT_EQ(r.attribute_double("/snapshots/000001", "time_s"), 12.5);
  EXPECT_EQ(r.members("/snapshots"), std::vector<std::string>{"000001"});
  const Provenance p = r.provenance();
  EXPECT_EQ(p.producer, "tidepile-test");
  EXPECT_FALSE(p.producer_version.empty());
  EXPECT_EQ(p.parameters_yaml, demo_provenance().parameters_yaml);
  EXPECT_EQ(p.input_hashes.at("sandpile"), "abc123");
  EXPECT_EQ(p.wall_time_s, 1.5);
  ASSERT_EQ(p.error_estimates.size(), 1u);
  EXPECT_EQ(p.error_estimates[0].value, 2.5e-9);
  EXPECT_EQ(p.error_estimates[0].unit, "1");
}

TEST(Artifact, WrongSchemaOrVersionNamesFileAndExpectation) {
  TempDir dir;
  const fs::path file = dir.path / "demo.h5";
  write_demo(file);
  Layout other = demo_layout();
  other.schema = "tidepile.other";
  const std::string wrong_schema = message_of([&] { Reader(file, other); });
  EXPECT_NE(wrong_schema.find(file.string()), std::string::npos) << wrong_schema;
  EXPECT_NE(wrong_schema.find("'tidepile.test'"), std::string::npos) << wrong_schema;
  EXPECT_NE(wrong_schema.find("'tidepile.other'"), std::string::npos) << wrong_schema;
  Layout newer = demo_layout();
  newer.version = 4;
  const std::string wrong_version = message_of([&] { Reader(file, newer); });
  EXPECT_NE(wrong_version.find("found 3"), std::string::npos) << wrong_version;
  EXPECT_NE(wrong_version.find("version 4"), std::string::npos) << wrong_version;
}

// Issue 29, item 16: why a file cannot be opened is said (it was all "not an HDF5 file"): a
// directory is not a regular file, a text file is not HDF5. (An unreadable file says "cannot be
// read (Permission denied)"; as root, as CI runs, every file is readable.)
TEST(Artifact, WhyAFileCannotBeOpenedIsSaid) {
  TempDir dir;
  fs::create_directories(dir.path / "folder.h5");
  std::ofstream(dir.path / "text.h5") << "not hdf5\n";
  EXPECT_NE(message_of([&] { Reader(dir.path / "folder.h5", demo_layout()); }).find("found not a regular file"),
            std::string::npos);
  EXPECT_NE(message_of([&] { Reader(dir.path / "text.h5", demo_layout()); }).find("found not an HDF5 file"),
            std::string::npos);
  EXPECT_NE(message_of([&] { (void)content_hash(dir.path / "text.h5"); }).find("found not an HDF5 file"),
            std::string::npos);
}

TEST(Artifact, MissingOrMisshapenDatasetIsNamed) {
  TempDir dir;
  const fs::path file = dir.path / "demo.h5";
  write_demo(file);
  Layout needs_more = demo_layout();
  needs_more.datasets.push_back({"/particles/velocity", DType::f64, {-1, 3}, "m/s", "velocities"});
  const std::string missing = message_of([&] { Reader(file, needs_more); });
  EXPECT_NE(missing.find("'/particles/velocity'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("found nothing"), std::string::npos) << missing;
  Layout other_shape = demo_layout();
  other_shape.datasets[0].shape = {-1, 4};
  const std::string shape = message_of([&] { Reader(file, other_shape); });
  EXPECT_NE(shape.find("found shape (4, 3), expected shape (N, 4)"), std::string::npos) << shape;
  Layout other_type = demo_layout();
  other_type.datasets[1].dtype = DType::f64;
  const std::string type = message_of([&] { Reader(file, other_type); });
  EXPECT_NE(type.find("found int32"), std::string::npos) << type;
  const std::string absent = message_of([&] { Reader(dir.path / "nope.h5", demo_layout()); });
  EXPECT_NE(absent.find("no such file"), std::string::npos) << absent;
}

// Issue 29, items 7 and 14: per-particle datasets of unequal length (read past their end before)
// and NaN or inf where values must be finite are refused by the reader, naming file and dataset;
// NaN where the layout says it means "not known" is read.
TEST(Artifact, RowsMustAgreeAndValuesBeFinite) {
  TempDir dir;
  const Layout layout =
      with_rows(Layout{"tidepile.test",
                       1,
                       "rows and finiteness",
                       {{"/particles/position", DType::f64, {-1, 3}, "m", "centres"},
                        {"/particles/id", DType::i32, {-1}, "1", "ids"},
                        {"/series/time", DType::f64, {-1}, "s", "not a particle row"},
                        {"/summary/known", DType::f64, {}, "1", "must be finite"},
                        {"/summary/maybe", DType::f64, {}, "1", "NaN: not known", true, false, {}, true}}},
                {{"/particles/", "particles"}});
  EXPECT_EQ(layout.find("/particles/id")->rows, "particles");
  EXPECT_EQ(layout.find("/series/time")->rows, "");
  const auto write = [&](const fs::path& file, Eigen::Index ids, double position, double known, double maybe) {
    Writer w(file, layout);
    w.write("/particles/position", MatN3::Constant(4, 3, position).eval());
    w.write("/particles/id", Eigen::VectorXi::Zero(ids).eval());
    w.write("/series/time", Eigen::VectorXd::Zero(7).eval());
    w.write_scalar("/summary/known", known);
    w.write_scalar("/summary/maybe", maybe);
    w.commit(demo_provenance());
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  write(dir.path / "good.h5", 4, 1.0, 2.0, nan);
  const Reader good(dir.path / "good.h5", layout);
  EXPECT_TRUE(std::isnan(good.scalar("/summary/maybe")));
  EXPECT_EQ(good.matrix("/particles/position").rows(), 4);
  write(dir.path / "short.h5", 3, 1.0, 2.0, 0.0);
  EXPECT_NE(message_of([&] {
              Reader(dir.path / "short.h5", layout);
            }).find("'/particles/id': found 3 rows, expected the 4 rows of /particles/position"),
            std::string::npos);
  write(dir.path / "nan.h5", 4, nan, inf, inf);
  const Reader bad(dir.path / "nan.h5", layout);  // opens: values are checked as they are read
  EXPECT_NE(message_of([&] {
              (void)bad.matrix("/particles/position");
            }).find((dir.path / "nan.h5").string() + ": '/particles/position': found nan at element 0"),
            std::string::npos);
  EXPECT_NE(message_of([&] { (void)bad.scalar("/summary/known"); }).find("found inf at element 0, expected finite"),
            std::string::npos);
  EXPECT_NE(message_of([&] { (void)bad.scalar("/summary/maybe"); }).find("expected a finite value or NaN"),
            std::string::npos);
}

TEST(Artifact, WriterThatThrowsLeavesNothingAtFinalPath) {
  TempDir dir;
  const fs::path file = dir.path / "broken.h5";
  EXPECT_THROW(
      {
        Writer w(file, demo_layout());
        w.write("/particles/position", demo_positions());
        throw std::runtime_error("simulated failure mid-run");
      },
      std::runtime_error);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::is_empty(dir.path)) << "temporary file left behind";
  {
    Writer incomplete(file, demo_layout());
    incomplete.write("/particles/position", demo_positions());
    EXPECT_THROW(incomplete.commit(demo_provenance()), Error);  // required datasets missing
  }
  EXPECT_TRUE(fs::is_empty(dir.path));
}

TEST(Artifact, IdenticalContentGivesIdenticalBytesAndHash) {
  TempDir dir;
  write_demo(dir.path / "a.h5");
  write_demo(dir.path / "b.h5");
  EXPECT_EQ(sha256_file(dir.path / "a.h5"), sha256_file(dir.path / "b.h5"));
  EXPECT_EQ(content_hash(dir.path / "a.h5"), content_hash(dir.path / "b.h5"));
}

TEST(Artifact, ContentHashIgnoresRunConditionsButSeesOneBitOfData) {
  TempDir dir;
  write_demo(dir.path / "ref.h5");
  write_demo(dir.path / "slow.h5", 0.0, 99.0, 2);
  write_demo(dir.path / "changed.h5", 1e-300);  // the smallest change to one coordinate
  EXPECT_NE(sha256_file(dir.path / "ref.h5"), sha256_file(dir.path / "slow.h5"));
  EXPECT_EQ(content_hash(dir.path / "ref.h5"), content_hash(dir.path / "slow.h5"));
  EXPECT_NE(content_hash(dir.path / "ref.h5"), content_hash(dir.path / "changed.h5"));
}

TEST(Artifact, WritingOutsideTheLayoutIsAnInternalError) {
  TempDir dir;
  Writer w(dir.path / "x.h5", demo_layout());
  EXPECT_THROW(w.write("/particles/undeclared", Eigen::VectorXd::Zero(3).eval()), Error);
  EXPECT_THROW(w.write("/particles/id", Eigen::VectorXd::Zero(3).eval()), Error);  // wrong dtype
}

TEST(Artifact, LayoutJsonListsEveryDataset) {
  const std::string json = layout_to_json(demo_layout());
  EXPECT_NE(json.find("\"schema\": \"tidepile.test\""), std::string::npos);
  for (const auto& d : demo_layout().datasets) EXPECT_NE(json.find(json_quote(d.path)), std::string::npos) << d.path;
  EXPECT_NE(json.find("\"shape\": [-1, 3], \"unit\": \"m\""), std::string::npos) << json;
}

TEST(Artifact, XdmfSidecarPointsAtTheSnapshotDatasets) {
  TempDir dir;
  write_demo(dir.path / "demo.h5");
  write_xdmf(dir.path / "demo.xdmf", dir.path / "demo.h5", 4,
             {{12.5, "/snapshots/000001/position", {{"fixed", "/particles/fixed", 1, DType::u8}}}});
  std::ifstream in(dir.path / "demo.xdmf");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find("<Time Value=\"12.5\"/>"), std::string::npos) << xml;
  EXPECT_NE(
      xml.find(
          "Dimensions=\"4 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">demo.h5:/snapshots/000001/position"),
      std::string::npos)
      << xml;
  EXPECT_NE(xml.find("NumberType=\"UChar\" Precision=\"1\""), std::string::npos) << xml;
  // Every referenced dataset exists in the artifact.
  Reader r(dir.path / "demo.h5", demo_layout());
  EXPECT_TRUE(r.has("/snapshots/000001/position"));
  EXPECT_TRUE(r.has("/particles/fixed"));
}

namespace {

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace

// Issue 29: a flipped bit in a sandpile checkpoint crashed libhdf5 1.10 inside a reader (H5HG_read,
// SIGSEGV). The seal in the user block is checked before HDF5 sees the file: one flipped bit at any
// of these offsets, in the seal or in HDF5's metadata or data, is a damaged file (an InputError
// naming it), never a crash and never a silently different value.
TEST(Artifact, EveryFlippedBitIsADamagedFileBeforeHdf5ReadsIt) {
  TempDir dir;
  const fs::path good = dir.path / "good.h5";
  const fs::path bad = dir.path / "bad.h5";
  write_demo(good);
  const std::string bytes = read_bytes(good);
  ASSERT_EQ(bytes.rfind("tidepile-seal sha256 ", 0), 0u);
  int flips = 0;
  for (std::size_t offset = 0; offset < bytes.size(); offset += 1 + offset / 7) {
    std::string flipped = bytes;
    flipped[offset] = static_cast<char>(flipped[offset] ^ (1 << (offset % 8)));
    write_bytes(bad, flipped);
    const std::string message = message_of([&] { Reader(bad, demo_layout()); });
    EXPECT_NE(message.find("found a damaged file"), std::string::npos) << "offset " << offset << ": " << message;
    EXPECT_NE(message_of([&] { (void)content_hash(bad); }).find("damaged"), std::string::npos) << offset;
    ++flips;
  }
  EXPECT_GT(flips, 60);
  write_bytes(bad, bytes.substr(0, bytes.size() - 1));
  EXPECT_NE(message_of([&] { Reader(bad, demo_layout()); }).find("found a damaged file"), std::string::npos);
}

// The seal is SHA-256 of every byte after the 512-byte user block, checked here by a second
// implementation (Python's hashlib, scripts/artifact_seal.py); a file without a seal, as h5py
// writes one, is read as it is, and a resealed edit reads again.
TEST(Artifact, SealAgreesWithAnIndependentSha256AndUnsealedFilesStillRead) {
  TempDir dir;
  const fs::path file = dir.path / "demo.h5";
  write_demo(file);
  const std::string script = std::string(TIDEPILE_SOURCE_DIR) + "/scripts/artifact_seal.py";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " check " + file.string()).c_str()), 0);
  std::string bytes = read_bytes(file);
  EXPECT_EQ(bytes.substr(21, 64), sha256_hex(std::string_view(bytes).substr(512)));
  write_bytes(dir.path / "unsealed.h5", bytes.substr(512));  // HDF5 finds its superblock at 0 now
  EXPECT_EQ(Reader(dir.path / "unsealed.h5", demo_layout()).scalar("/summary/gravity"), 1e-4);
  const std::string edit = "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + file.string() +
                           "', 'r+'); f['summary/gravity'][()] = 2e-4; f.close()\"";
  ASSERT_EQ(std::system(edit.c_str()), 0);
  EXPECT_NE(std::system(("/usr/bin/python3 " + script + " check " + file.string() + " 2>/dev/null").c_str()), 0);
  EXPECT_NE(message_of([&] { Reader(file, demo_layout()); }).find("found a damaged file"), std::string::npos);
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " reseal " + file.string()).c_str()), 0);
  EXPECT_EQ(Reader(file, demo_layout()).scalar("/summary/gravity"), 2e-4);
}
