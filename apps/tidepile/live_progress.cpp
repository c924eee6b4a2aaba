#include "live_progress.hpp"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

namespace tidepile {

namespace {

/// stderr, with one status line kept under the log: each log line first clears it, then it is
/// drawn again. The line is cut to the terminal's width, since a wrapped line cannot be cleared.
class StatusLineSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  void set_status(std::string text) {
    const std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::move(text);
    const std::size_t width = columns();
    if (status_.size() >= width) status_.resize(width > 1 ? width - 1 : 0);
    std::fputs("\r\033[K", stderr);
    std::fputs(status_.c_str(), stderr);
    std::fflush(stderr);
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t formatted;
    formatter_->format(msg, formatted);
    std::fputs("\r\033[K", stderr);
    std::fwrite(formatted.data(), 1, formatted.size(), stderr);
    std::fputs(status_.c_str(), stderr);
    std::fflush(stderr);
  }
  void flush_() override { std::fflush(stderr); }

 private:
  static std::size_t columns() {
    winsize w{};
    return ::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0 ? w.ws_col : 80;
  }
  std::string status_;
};

std::shared_ptr<StatusLineSink> terminal_sink;

}  // namespace

std::function<void(const workflow::RunSnapshot&)> live_progress(double log_interval_s) {
  if (::isatty(STDERR_FILENO) && spdlog::default_logger()->level() <= spdlog::level::info) {
    terminal_sink = std::make_shared<StatusLineSink>();
    auto logger = std::make_shared<spdlog::logger>("tidepile", terminal_sink);
    logger->set_pattern("[%l] %v");
    logger->set_level(spdlog::default_logger()->level());
    spdlog::set_default_logger(logger);
    return [](const workflow::RunSnapshot& s) { terminal_sink->set_status(s.summary()); };
  }
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [last, log_interval_s](const workflow::RunSnapshot& s) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - *last).count() < log_interval_s) return;
    *last = now;
    spdlog::info("progress: {}", s.summary());
  };
}

void end_live_progress() {
  if (terminal_sink) terminal_sink->set_status("");
}

}  // namespace tidepile
