// The main of every test executable, in place of gtest_main. ctest runs each TEST on its own
// (gtest_discover_tests) and counts a skipped test as passed; GoogleTest skips every test of a
// fixture whose SetUpTestSuite failed, so a broken fixture passed silently. This main reports
// such a test as failed, and leaves a real skip (GTEST_SKIP() with its reason) a skip.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

namespace {

bool setup_failed(const ::testing::TestInfo& test) {
  const auto* suite = ::testing::UnitTest::GetInstance()->GetTestSuite(0);
  for (int i = 0; suite != nullptr; suite = ::testing::UnitTest::GetInstance()->GetTestSuite(++i))
    if (std::string(suite->name()) == test.test_suite_name()) return suite->ad_hoc_test_result().Failed();
  return false;
}

/// GoogleTest's own printer, but a test skipped because its fixture failed prints as FAILED, and
/// then the run's summary is this one's (the default would list those tests as SKIPPED).
class FixtureFailuresFail : public ::testing::EmptyTestEventListener {
 public:
  explicit FixtureFailuresFail(::testing::TestEventListener* printer) : printer_(printer) {}
  void OnTestProgramStart(const ::testing::UnitTest& u) override { printer_->OnTestProgramStart(u); }
  void OnTestIterationStart(const ::testing::UnitTest& u, int i) override { printer_->OnTestIterationStart(u, i); }
  void OnEnvironmentsSetUpStart(const ::testing::UnitTest& u) override { printer_->OnEnvironmentsSetUpStart(u); }
  void OnEnvironmentsSetUpEnd(const ::testing::UnitTest& u) override { printer_->OnEnvironmentsSetUpEnd(u); }
  void OnTestSuiteStart(const ::testing::TestSuite& s) override { printer_->OnTestSuiteStart(s); }
  void OnTestStart(const ::testing::TestInfo& t) override { printer_->OnTestStart(t); }
  void OnTestPartResult(const ::testing::TestPartResult& r) override { printer_->OnTestPartResult(r); }
  void OnTestEnd(const ::testing::TestInfo& t) override {
    if (t.result()->Skipped() && setup_failed(t)) {
      std::printf("[  FAILED  ] %s.%s: its fixture's SetUpTestSuite failed (above)\n", t.test_suite_name(), t.name());
      broken_ = true;
      return;
    }
    printer_->OnTestEnd(t);
  }
  void OnTestSuiteEnd(const ::testing::TestSuite& s) override { printer_->OnTestSuiteEnd(s); }
  void OnEnvironmentsTearDownStart(const ::testing::UnitTest& u) override { printer_->OnEnvironmentsTearDownStart(u); }
  void OnEnvironmentsTearDownEnd(const ::testing::UnitTest& u) override { printer_->OnEnvironmentsTearDownEnd(u); }
  void OnTestIterationEnd(const ::testing::UnitTest& u, int i) override {
    if (!broken_) return printer_->OnTestIterationEnd(u, i);
    std::printf("[  FAILED  ] a fixture's SetUpTestSuite failed: its tests did not run\n");
  }
  void OnTestProgramEnd(const ::testing::UnitTest& u) override { printer_->OnTestProgramEnd(u); }

 private:
  std::unique_ptr<::testing::TestEventListener> printer_;
  bool broken_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
  listeners.Append(new FixtureFailuresFail(listeners.Release(listeners.default_result_printer())));
  return RUN_ALL_TESTS();
}
