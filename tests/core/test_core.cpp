#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/json.hpp"
#include "tidepile/core/machine.hpp"
#include "tidepile/core/process.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/core/version.hpp"

using namespace tidepile;

// Reference values from an independent Python implementation of SplitMix64 seeding and
// xoshiro256** (Blackman & Vigna's published algorithm), seed 12345.
TEST(Rng, MatchesTheReferenceAlgorithmBitForBit) {
  Rng rng(12345);
  EXPECT_EQ(rng.next(), 0xbe6a36374160d49bULL);
  EXPECT_EQ(rng.next(), 0x214aaa0637a688c6ULL);
  EXPECT_EQ(rng.next(), 0xf69d16de9954d388ULL);
}

TEST(Rng, UniformHasTheMomentsOfU01) {
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sum_sq / n, 1.0 / 3.0, 4 * std::sqrt(4.0 / 45 / n));
}

// FIPS 180-2 test vector.
TEST(Hash, Sha256OfAbc) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Sha256 incremental;
  incremental.update("a").update("bc");
  EXPECT_EQ(incremental.hex(), sha256_hex("abc"));
}

TEST(Hash, MissingFileIsAnInputError) { EXPECT_THROW(sha256_file("/nonexistent/file.h5"), InputError); }

TEST(Errors, ProblemNamesFileKeyFoundAndExpected) {
  const InputError e(InputProblem{"run.yaml:3", "gravity", "'-1'", "a number > 0"});
  EXPECT_STREQ(e.what(), "run.yaml:3: 'gravity': found '-1', expected a number > 0");
  EXPECT_EQ(e.code(), ExitCode::bad_input);
}

TEST(Json, QuotesAndNumbers) {
  EXPECT_EQ(json_quote("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
  EXPECT_EQ(json_number(0.1), "0.1");
  EXPECT_EQ(json_number(std::nan("")), "null");
}

TEST(Progress, AResumedRunCountsItsEarlierWallTimeAndTakesTheEtaFromItsOwnPace) {
  Progress progress("test", 100.0);
  progress.resume(1000.0, 50.0);  // half done after 1000 s of earlier segments
  EXPECT_GE(progress.elapsed_s(), 1000.0);
  EXPECT_TRUE(std::isnan(progress.eta_s(50.0)));  // nothing done in this segment yet
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double here_s = progress.elapsed_s() - 1000.0;
  // 25 s simulated in `here_s`: the remaining 25 s take as long (the whole-run mean would say ~333 s)
  const double eta_s = progress.eta_s(75.0);
  EXPECT_GE(eta_s, here_s);
  EXPECT_LT(eta_s, here_s + 1.0);
  EXPECT_EQ(progress.eta_s(100.0), 0.0);
}

TEST(Progress, DurationText) {
  EXPECT_EQ(format_duration(5.4), "5s");
  EXPECT_EQ(format_duration(125), "2m05s");
  EXPECT_EQ(format_duration(3723), "1h02m03s");
  for (const double s : {0.0, 5.0, 125.0, 3723.0, 36000.0}) EXPECT_EQ(parse_duration(format_duration(s)), s);
  for (const char* text : {"", "?", "5", "m", "1x", "3s4", "-5s"}) EXPECT_FALSE(parse_duration(text)) << text;
}

// The idle time of the processors this process may use (the thread governor's measure): it never
// decreases, and over a stretch of wall time it cannot exceed that time on every one of them.
TEST(CpuIdle, AtMostTheWallTimeOnEveryAllowedProcessor) {
  cpu_set_t allowed;
  ASSERT_EQ(::sched_getaffinity(0, sizeof allowed, &allowed), 0);
  const double cpus = CPU_COUNT(&allowed);
  const auto before = idle_cpu_seconds();
  ASSERT_TRUE(before);
  const auto start = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto after = idle_cpu_seconds();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(after);
  EXPECT_GE(*after, *before);
  const double tick_s = 1.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
  EXPECT_LE(*after - *before, cpus * (wall_s + 2 * tick_s));
}

// What the runner reads back from a stage's log (issue 30): the line of a real stage log, and any
// line Progress writes, read back to the same numbers; other lines are not progress.
TEST(Progress, TheRunnerReadsBackWhatAStageLogs) {
  const auto l = parse_progress_line("[info] tidepile-local:  14.1%  simulated 360 of 2558 s  wall 10s  ETA 1m03s");
  ASSERT_TRUE(l);
  EXPECT_EQ(l->task, "tidepile-local");
  EXPECT_DOUBLE_EQ(l->percent, 14.1);
  EXPECT_DOUBLE_EQ(l->simulated_s, 360);
  EXPECT_DOUBLE_EQ(l->total_s, 2558);
  EXPECT_DOUBLE_EQ(l->wall_s, 10);
  EXPECT_DOUBLE_EQ(l->eta_s, 63);
  const ProgressLine written{"tidepile-reshape encounter: x", 7.5, 12.25, 900, 3723, NAN};
  const auto back = parse_progress_line(format_progress_line(written));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->task, written.task);
  EXPECT_DOUBLE_EQ(back->percent, 7.5);
  EXPECT_DOUBLE_EQ(back->simulated_s, 12.25);
  EXPECT_DOUBLE_EQ(back->wall_s, 3723);
  EXPECT_TRUE(std::isnan(back->eta_s));
  EXPECT_FALSE(parse_progress_line("[info] wrote out.h5 (12.0% of the disk)"));
  EXPECT_FALSE(parse_progress_line("[info] x: 5%  simulated 1 of 2 s  wall ?  ETA 1s"));
}

// The code identity (issue 29): an executable's bytes with its version block blanked. Builds that
// differ only in the version text (another commit, of any length) are the same code; a change
// anywhere else, or a second block, is not. The marker's own literal (followed by NUL) is ignored.
TEST(CodeIdentity, OnlyTheVersionBlockIsLeftOut) {
  const std::string marker = tidepile::version_block_marker;
  const auto executable = [&](const std::string& code, const std::string& version) {
    std::string block = marker + version;
    block.resize(tidepile::version_block_size, '\0');
    return code + marker + std::string(1, '\0') + "more code" + block + "tail";
  };
  const std::string a = tidepile::code_identity_of_bytes(executable("machine code", "0.1.0+abc1234-dirty"));
  EXPECT_EQ(a, tidepile::code_identity_of_bytes(executable("machine code", "0.1.0+def5678")));
  EXPECT_NE(a, tidepile::code_identity_of_bytes(executable("machine c0de", "0.1.0+abc1234-dirty")));
  EXPECT_EQ(a.rfind("sha256:", 0), 0u);
  EXPECT_EQ(a.size(), 7u + 64u);
  const std::string twice = executable("x", "1") + executable("y", "2");
  EXPECT_NE(tidepile::code_identity_of_bytes(twice),
            tidepile::code_identity_of_bytes(executable("x", "3") + executable("y", "2")));
  // A real executable (this test's) holds exactly one block: its identity leaves the version text out,
  // so it differs from the plain hash of its bytes, and the text is the one version() reads.
  std::ifstream in("/proc/self/exe", std::ios::binary);
  const std::string self((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(tidepile::code_identity(), "sha256:" + tidepile::sha256_hex(self));
  EXPECT_NE(self.find(marker + std::string(tidepile::version())), std::string::npos);
  EXPECT_FALSE(tidepile::version().empty());
}

// Issue 29, item 2: a write that cannot complete (here the file-size limit, as a full disk would)
// leaves neither a short file under the name nor a temporary, and says why.
TEST(TextFile, AWriteThatCannotCompleteLeavesNothingAndSaysWhy) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tidepile-text-file-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  tidepile::write_text_file(dir / "ok.yaml", "key: value\n");
  EXPECT_EQ(tidepile::read_text_file(dir / "ok.yaml").value_or(""), "key: value\n");
  struct rlimit old {};
  ::getrlimit(RLIMIT_FSIZE, &old);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 64;
  ::setrlimit(RLIMIT_FSIZE, &small);
  std::string message;
  tidepile::ExitCode code = tidepile::ExitCode::ok;
  try {
    tidepile::write_text_file(dir / "big.yaml", std::string(4096, 'x'));
  } catch (const tidepile::Error& e) {
    message = e.what();
    code = e.code();
  }
  EXPECT_EQ(code, tidepile::ExitCode::bad_input);  // the disk is the user's to mend: exit 2
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find("cannot write " + (dir / "big.yaml").string() + " (write failed: File too large)"),
            std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(dir / "big.yaml"));
  std::size_t left = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++left;
  EXPECT_EQ(left, 1u);  // ok.yaml only: no temporary left behind
  fs::remove_all(dir);
}

// Issue 29, item 16: the NAME.tmp-PID a killed writer leaves is removed by the next writer of
// NAME; one of a live process (another writer at work) is kept.
TEST(TextFile, AKilledWritersTemporaryIsRemovedByTheNextWriter) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tidepile-stale-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // its pid is now nobody's
  const fs::path dead = dir / ("out.yaml.tmp-" + std::to_string(child));
  const fs::path live = dir / "out.yaml.tmp-1";  // init: always alive
  const fs::path other = dir / ("other.yaml.tmp-" + std::to_string(child));
  for (const auto& p : {dead, live, other}) std::ofstream(p) << "half";
  tidepile::write_text_file(dir / "out.yaml", "done\n");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));  // another output's
  fs::remove_all(dir);
}

namespace {
volatile std::sig_atomic_t term_seen = 0;
void note_term(int /*signal*/) { term_seen = 1; }
}  // namespace

// A child sent SIGTERM at once, before it may have reached its exec, still ends by it: with the
// parent's flag-setting handler (as the runner's), a signal that met the handler's copy in the
// child between fork and exec used to leave the child running to its end through a stop.
TEST(Process, AChildStoppedAsItStartsEndsByTheSignal) {
  struct sigaction handler {
  }, before{};
  handler.sa_handler = note_term;
  sigemptyset(&handler.sa_mask);
  ASSERT_EQ(::sigaction(SIGTERM, &handler, &before), 0);
  const auto dir = std::filesystem::temp_directory_path();
  int survived = 0;
  for (int i = 0; i < 40; ++i) {
    const int pid = tidepile::spawn_process({"sleep", "20"}, dir / "spawn-out.txt", dir / "spawn-err.txt");
    ::kill(pid, SIGTERM);
    int status = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (::waitpid(pid, &status, WNOHANG) == 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (!WIFSIGNALED(status) || WTERMSIG(status) != SIGTERM) {
      ++survived;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
  }
  ::sigaction(SIGTERM, &before, nullptr);
  EXPECT_EQ(survived, 0);
  EXPECT_EQ(term_seen, 0);  // the signals went to the children, none to this process
}
