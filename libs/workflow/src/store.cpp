#include "tidepile/workflow/store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <utility>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile::workflow {

namespace fs = std::filesystem;

std::string cache_key(const EntryMeta& m) {
  Sha256 h;
  h.update("tidepile cache key v2\n");
  h.update("executable=" + m.executable + "\ncode=" + m.code + "\nparams=\n" + m.params_yaml + "\n");
  for (const auto& [name, hash] : m.input_hashes) h.update("input " + name + "=" + hash + "\n");
  return h.hex();
}

std::string meta_to_yaml(const EntryMeta& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "key" << YAML::Value << m.key;
  out << YAML::Key << "executable" << YAML::Value << m.executable;
  out << YAML::Key << "version" << YAML::Value << m.version;
  out << YAML::Key << "code" << YAML::Value << m.code;
  out << YAML::Key << "label" << YAML::Value << m.label;
  out << YAML::Key << "wall_time_s" << YAML::Value << m.wall_time_s;
  out << YAML::Key << "output_hash" << YAML::Value << m.output_hash;
  out << YAML::Key << "output_file" << YAML::Value << m.output_file;
  out << YAML::Key << "input_hashes" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, hash] : m.input_hashes) out << YAML::Key << name << YAML::Value << hash;
  out << YAML::EndMap;
  out << YAML::Key << "params_yaml" << YAML::Value << YAML::Literal << m.params_yaml;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

EntryMeta meta_from_yaml(const std::string& text) {
  const YAML::Node n = YAML::Load(text);
  EntryMeta m;
  m.key = n["key"].as<std::string>();
  m.executable = n["executable"].as<std::string>();
  m.version = n["version"].as<std::string>();
  m.code = n["code"].as<std::string>("label " + m.version);
  m.label = n["label"].as<std::string>("");
  m.wall_time_s = n["wall_time_s"].as<double>(0.0);
  m.output_hash = n["output_hash"].as<std::string>("");
  m.output_file = n["output_file"].as<std::string>("");  // "": an older entry, told by Store::meta
  for (const auto& e : n["input_hashes"]) m.input_hashes[e.first.as<std::string>()] = e.second.as<std::string>();
  m.params_yaml = n["params_yaml"].as<std::string>("");
  return m;
}

Store::Store(fs::path root) : root_(std::move(root)) {
  for (const char* sub : {"objects", "tmp", "locks", "runs"}) {
    std::error_code ec;
    fs::create_directories(root_ / sub, ec);
    if (ec)
      throw InputError(InputProblem{root_.string(), "--store", "'" + (root_ / sub).string() + "': " + ec.message(),
                                    "a directory the store can be made and written in"});
  }
}

fs::path Store::entry(const std::string& key) const { return root_ / "objects" / key.substr(0, 2) / key; }

bool Store::has(const std::string& key) const { return fs::exists(entry(key) / "meta.yaml"); }

std::optional<EntryMeta> Store::meta(const std::string& key) const {
  std::ifstream in(entry(key) / "meta.yaml");
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  EntryMeta m;
  try {
    m = meta_from_yaml(text.str());
  } catch (const YAML::Exception&) {
    return std::nullopt;  // an emptied or cut meta.yaml: the entry is broken (broken() says so)
  }
  if (m.output_file.empty()) m.output_file = fs::exists(entry(key) / "output.h5") ? "output.h5" : "stdout.txt";
  return m;
}

std::string Store::broken(const std::string& key) const {
  const std::optional<EntryMeta> m = meta(key);
  if (!m) return has(key) ? "its meta.yaml is unreadable" : "its meta.yaml is missing";
  const fs::path output = entry(key) / m->output_file;
  if (!fs::exists(output)) return "its " + m->output_file + " is missing";
  try {
    const std::string now = m->output_file == "output.h5" ? artifact::content_hash(output) : sha256_file(output);
    if (now != m->output_hash)
      return "its output's content hash " + now.substr(0, 12) + " is not the " + m->output_hash.substr(0, 12) +
             " it was published with";
  } catch (const std::exception& e) {
    return std::string("its output cannot be read (") + e.what() + ")";
  }
  return "";
}

fs::path Store::make_workdir(const std::string& key) const {
  static std::atomic<int> counter{0};
  const fs::path dir = root_ / "tmp" / fmt::format("{}.{}.{}", key.substr(0, 16), ::getpid(), counter++);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

namespace {
constexpr const char* resume_suffix = ".resume";
constexpr const char* segment_log_prefix = "log.segment-";

bool is_checkpoint(const fs::path& file) {
  const std::string name = file.filename().string();
  const std::string tail = ".checkpoint.h5";  // not a half-written "….checkpoint.h5.tmp-PID"
  return name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

fs::path Store::resume_dir(const std::string& key) const { return root_ / "tmp" / (key + resume_suffix); }

fs::path Store::prepare_resume_dir(const std::string& key, bool fresh) const {
  const fs::path dir = resume_dir(key);
  if (fresh) fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<fs::path> left{fs::directory_iterator(dir), fs::directory_iterator()};
  const auto segments = std::count_if(left.begin(), left.end(), [](const fs::path& p) {
    return p.filename().string().rfind(segment_log_prefix, 0) == 0;
  });
  for (const fs::path& p : left) {
    const std::string name = p.filename().string();
    if (is_checkpoint(p) || name.rfind(segment_log_prefix, 0) == 0) continue;
    if (name == "log.txt") {
      fs::rename(p, dir / fmt::format("{}{}.txt", segment_log_prefix, segments + 1));
      continue;
    }
    fs::remove_all(p);  // outputs, temporaries and batch-system files of the interrupted run
  }
  return dir;
}

bool Store::holds_checkpoint(const fs::path& workdir) {
  if (!fs::is_directory(workdir)) return false;
  return std::any_of(fs::directory_iterator(workdir), fs::directory_iterator(),
                     [](const fs::directory_entry& e) { return is_checkpoint(e.path()); });
}

std::vector<std::string> Store::resume_keys() const {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(root_ / "tmp"))
    if (e.path().extension() == resume_suffix) out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

void Store::publish(const fs::path& workdir, const EntryMeta& meta) const {
  write_text_file(workdir / "meta.yaml", meta_to_yaml(meta));
  const fs::path target = entry(meta.key);
  fs::create_directories(target.parent_path());
  if (fs::exists(target)) {  // --force: move the old entry aside first, then drop it
    const fs::path old = make_workdir(meta.key + "-old");
    fs::remove(old);
    fs::rename(target, old);
    fs::remove_all(old);
  }
  fs::rename(workdir, target);
}

void Store::remove(const std::string& key) const { fs::remove_all(entry(key)); }

std::vector<std::string> Store::keys() const {
  std::vector<std::string> out;
  for (const auto& prefix : fs::directory_iterator(root_ / "objects"))
    for (const auto& e : fs::directory_iterator(prefix.path())) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

Store::Lock::Lock(Lock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
Store::Lock& Store::Lock::operator=(Lock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}
Store::Lock::~Lock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

Store::Lock Store::try_lock(const std::string& key) const {
  const fs::path file = root_ / "locks" / (key + ".lock");
  const int fd = ::open(file.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(ExitCode::internal, "cannot open lock file " + file.string());
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return Lock();
  }
  return Lock(fd);
}

namespace {
double seconds_since_epoch(fs::file_time_type t) {
  const auto sys = std::chrono::file_clock::to_sys(t);
  return std::chrono::duration<double>(sys.time_since_epoch()).count();
}
}  // namespace

Store::Lock Store::take_run_lease() const {
  static std::atomic<int> runs{0};
  const fs::path file = root_ / "locks" / fmt::format("run-{}-{}.lease", ::getpid(), runs++);
  const int fd = ::open(file.c_str(), O_CREAT | O_RDWR | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (fd >= 0) ::close(fd);
    throw Error(ExitCode::internal, "cannot take the run lease " + file.string());
  }
  return Lock(fd);  // its mtime is the run's start
}

std::vector<double> Store::live_run_starts() const {
  std::vector<double> starts;
  for (const auto& e : fs::directory_iterator(root_ / "locks")) {
    if (e.path().extension() != ".lease") continue;
    const int fd = ::open(e.path().c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // nobody holds it: the run is over
      std::error_code ignored;
      fs::remove(e.path(), ignored);
    } else {
      std::error_code ec;
      const auto t = fs::last_write_time(e.path(), ec);
      if (!ec) starts.push_back(seconds_since_epoch(t));
    }
    ::close(fd);
  }
  return starts;
}

void Store::touch(const std::string& key) const {
  std::error_code ignored;
  fs::last_write_time(entry(key) / "meta.yaml", fs::file_time_type::clock::now(), ignored);
}

double Store::last_used(const std::string& key) const {
  std::error_code ec;
  const auto t = fs::last_write_time(entry(key) / "meta.yaml", ec);
  return ec ? 0.0 : seconds_since_epoch(t);
}

}  // namespace tidepile::workflow
