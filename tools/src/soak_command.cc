// riderless soak: a long real-time run with a primary and a standby, the controller in charge
// killed (kill -9) every 30 s and restarted 2 s later with the plain command line, a live
// gain swap every 10 s, every service's metrics scraped every second (issue 24). It reports
// the missed periods of each kill (those in a machine stall, seen by the stall witness, apart),
// the misses no stall explains over the whole run, and each service's resident memory,
// threads and open files over time.

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/bus/options.h"
#include "riderless/plant/recorder.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/process/data_dir.h"
#include "riderless/process/shutdown.h"
#include "riderless/process/stall_witness.h"
#include "subcommand.h"

namespace riderless::tools {
namespace {

using process::ChildProcess;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
constexpr std::int64_t kPeriodNs = 10'000'000;

struct SoakOptions {
  double duration_s = 3600, kill_every_s = 30, restart_after_s = 2, swap_every_s = 10;
  std::string plant_mw = "cyclonedds", controller_mw = "cyclonedds";
  int domain = 0;
  bool rt = false, json = false;
  std::string out;  // the per-second samples, CSV
};

// What /proc says of a process now; -1 where it cannot be read (the process is gone).
struct ProcSample {
  long rss_kb = -1;
  int threads = -1, fds = -1;
};

ProcSample SampleProc(pid_t pid) {
  ProcSample s;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kb = std::stol(line.substr(6));
    if (line.rfind("Threads:", 0) == 0) s.threads = std::stoi(line.substr(8));
  }
  if (DIR* d = opendir(("/proc/" + std::to_string(pid) + "/fd").c_str())) {
    s.fds = 0;
    while (const dirent* e = readdir(d)) s.fds += e->d_name[0] != '.';
    closedir(d);
  }
  return s;
}

// One service process and what was seen of it, second by second.
struct Service {
  std::string name;
  int port = 0;
  std::unique_ptr<ChildProcess> process;
  double started_s = 0;
  std::vector<std::pair<double, ProcSample>> samples;  // (time since the soak's start, sample)
  std::uint64_t scrapes = 0, scrape_failures = 0;
  bool controller = false;
  int slot = -1;  // controllers: which of the two ports it has
  std::uint32_t source_id = 0;  // controllers: as they say it
};

std::uint32_t SourceIdOf(ChildProcess& c) {
  const std::string err = c.Stderr();
  const auto at = err.find("source_id ");
  return at == std::string::npos ? 0 : static_cast<std::uint32_t>(std::stoul(err.substr(at + 10)));
}

// The run's parts: started, driven second by second, then judged.
class Soak {
 public:
  explicit Soak(const SoakOptions& o) : o_(o), dir_(process::ExecutableDir()) {
    tmp_ = std::filesystem::temp_directory_path() /
           ("riderless-soak-" + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp_);
    schedules_ = {process::DataFile("gains/schedules/paper-prototype.json"),
                  process::DataFile("gains/schedules/paper-gain-size.json")};
    std::filesystem::copy_file(schedules_[0], Active(), std::filesystem::copy_options::overwrite_existing);
  }
  ~Soak() { std::filesystem::remove_all(tmp_); }
  int Run();

 private:
  std::string Active() const { return (tmp_ / "active.json").string(); }
  std::vector<std::string> Common(const std::string& program, const std::string& mw, int port) const {
    std::vector<std::string> argv = {dir_ + "/" + program, "--domain", std::to_string(o_.domain),
                                     "--middleware", mw, "--http", ":" + std::to_string(port)};
    if (o_.rt && program != "riderless-monitor") argv.push_back("--rt");  // the monitor has none
    return argv;
  }
  double Now() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  Service& StartController(int slot, bool standby);
  Service& StartService(const std::string& name, std::vector<std::string> argv, int port);
  std::string plant_record() const { return (tmp_ / "soak.csv").string(); }
  void Print(const nlohmann::json& verdict) const;
  void Tick(double t);
  void KillTheOneInCharge(double t);
  void Swap();
  nlohmann::json Judge(const nlohmann::json& plant, const std::vector<process::Stall>& stalls);
  static nlohmann::json Memory(const Service& s);

  SoakOptions o_;
  std::string dir_;
  std::filesystem::path tmp_;
  std::vector<std::string> schedules_;
  int swaps_ = 0;
  Clock::time_point start_ = Clock::now();
  std::vector<std::unique_ptr<Service>> services_;  // every process started, in order
  Service* plant_ = nullptr;
  Service* monitor_ = nullptr;
  int controllers_started_ = 0;
  std::unique_ptr<bus::Participant> bus_;
  std::unique_ptr<bus::Reader<bus::PlantStatus>> statuses_;
  std::uint32_t in_charge_ = 0;
  std::vector<std::int64_t> kills_ns_;
  std::vector<double> kills_s_;
  struct Restart {
    double at_s;
    int slot;
  };
  std::vector<Restart> restarts_;
  std::ofstream csv_;
};

Service& Soak::StartController(int slot, bool standby) {
  auto s = std::make_unique<Service>();
  s->controller = true;
  s->slot = slot;
  s->name = "controller-" + std::to_string(++controllers_started_);
  s->port = 20000 + o_.domain * 8 + 2 + slot;
  auto argv = Common("riderless-controller", o_.controller_mw, s->port);
  argv.insert(argv.end(), {"--gains", Active(), "--json"});
  if (standby) argv.push_back("--standby");
  s->process = std::make_unique<ChildProcess>(argv);
  s->started_s = Now();
  services_.push_back(std::move(s));
  return *services_.back();
}

void Soak::Swap() {
  // Replaced whole (rename), as an operator's deployment tool would: the controllers watch it.
  const std::string next = schedules_[static_cast<std::size_t>(++swaps_) % schedules_.size()];
  const std::string part = Active() + ".tmp";
  std::filesystem::copy_file(next, part, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(part, Active());
}

void Soak::KillTheOneInCharge(double t) {
  for (auto& sp : services_) {
    Service& c = *sp;
    if (!c.controller) continue;
    if (c.source_id == 0) c.source_id = SourceIdOf(*c.process);
    if (c.source_id == in_charge_ && c.process->Running()) {
      kills_ns_.push_back(bus::MonotonicNowNs());
      kills_s_.push_back(t);
      c.process->Kill();
      restarts_.push_back({t + o_.restart_after_s, c.slot});
      return;
    }
  }
  std::cerr << "riderless soak: at " << t << " s no running controller is in charge (source_id "
            << in_charge_ << "): no kill\n";
}

void Soak::Tick(double t) {
  bus::PlantStatus st;
  while (statuses_->Take(st)) in_charge_ = st.commander_source_id;
  for (auto& s : services_) {
    if (!s->process->Running()) continue;
    const ProcSample p = SampleProc(s->process->pid());
    s->samples.emplace_back(t, p);
    httplib::Client client("127.0.0.1", s->port);
    client.set_connection_timeout(0, 200'000);
    client.set_read_timeout(0, 500'000);
    const auto res = client.Get("/metrics");
    ++s->scrapes;
    if (!res || res->status != 200) ++s->scrape_failures;
    if (csv_) {
      csv_ << t << ',' << s->name << ',' << p.rss_kb << ',' << p.threads << ',' << p.fds << ','
           << (res && res->status == 200 ? res->body.size() : 0) << '\n';
    }
  }
  for (auto it = restarts_.begin(); it != restarts_.end();) {
    if (t < it->at_s) {
      ++it;
      continue;
    }
    StartController(it->slot, false);  // the plain command line: it stands by
    it = restarts_.erase(it);
  }
}

Service& Soak::StartService(const std::string& name, std::vector<std::string> argv, int port) {
  auto s = std::make_unique<Service>();
  s->name = name;
  s->port = port;
  s->process = std::make_unique<ChildProcess>(std::move(argv));
  s->started_s = Now();
  services_.push_back(std::move(s));
  return *services_.back();
}

int Soak::Run() {
  if (!o_.out.empty()) {
    csv_.open(o_.out);
    csv_ << "t_s,service,rss_kb,threads,fds,metrics_bytes\n";
  }
  process::StallWitness witness;
  bus::BusOptions bo;
  bo.domain_id = o_.domain;
  bo.middleware = bus::ParseMiddleware(o_.plant_mw);
  bus_ = bus::CreateParticipant(bo);
  statuses_ = bus_->CreateReader<bus::PlantStatus>({1});
  const int base = 20000 + o_.domain * 8;
  auto monitor = Common("riderless-monitor", o_.plant_mw, base + 1);
  monitor.push_back("--json");
  monitor_ = &StartService("monitor", monitor, base + 1);
  StartController(0, false);
  StartController(1, true);
  const std::string record = (tmp_ / "soak.csv").string();
  auto plant = Common("riderless-plant", o_.plant_mw, base);
  plant.insert(plant.end(), {"--scenario", "paper-controlled", "--mode", "realtime", "--duration",
                             std::to_string(o_.duration_s), "--record", record, "--record-legs",
                             "--json"});
  plant_ = &StartService("plant", plant, base);
  double next_kill = o_.kill_every_s, next_swap = o_.swap_every_s;
  bool monitor_lost = false;
  for (int k = 1; plant_->process->Running() && !process::ShutdownRequested(); ++k) {
    if (!monitor_->process->Running()) {
      std::cerr << "riderless soak: the monitor exited\n" << monitor_->process->Describe();
      monitor_lost = true;
      break;
    }
    std::this_thread::sleep_until(start_ + std::chrono::seconds(k));  // the soak's pace
    const double t = Now();
    if (t >= next_swap) {
      Swap();
      next_swap += o_.swap_every_s;
    }
    if (t >= next_kill && t < o_.duration_s - 2) {
      KillTheOneInCharge(t);
      next_kill += o_.kill_every_s;
    }
    Tick(t);
  }
  const int plant_rc = plant_->process->Stop(SIGINT, 10s);
  const std::vector<process::Stall> stalls = witness.Stop();
  for (auto& s : services_) {
    if (s.get() != plant_ && s->process->Running()) s->process->Stop(SIGINT, 5s);
  }
  const auto lines = plant_->process->StdoutLines();
  if (plant_rc != 0 || lines.empty()) {
    std::cerr << "riderless soak: the plant ended with " << plant_rc << "\n"
              << plant_->process->Describe();
    return 1;
  }
  nlohmann::json verdict = Judge(nlohmann::json::parse(lines.back()), stalls);
  if (monitor_lost) verdict["passed"] = false;
  Print(verdict);
  return verdict["passed"].get<bool>() ? 0 : 1;
}

nlohmann::json Soak::Memory(const Service& s) {
  // From the first sample a minute after the service started (its caches warm) to 5 s before
  // its last (a service's teardown, its summary built, is no part of its steady state); the
  // growth is the largest resident size in that span against the one at a minute.
  const double end = s.samples.empty() ? 0 : s.samples.back().first - 5;
  const ProcSample* at_minute = nullptr;
  const ProcSample* first = nullptr;
  const ProcSample* last = nullptr;
  long rss_max = 0;
  int threads_max = 0, fds_max = 0;
  for (const auto& [t, p] : s.samples) {
    if (p.rss_kb < 0) continue;
    if (first == nullptr) first = &p;
    last = &p;
    if (t > end) continue;
    if (t - s.started_s >= 60 && at_minute == nullptr) at_minute = &p;
    if (at_minute != nullptr) rss_max = std::max(rss_max, p.rss_kb);
    threads_max = std::max(threads_max, p.threads);
    fds_max = std::max(fds_max, p.fds);
  }
  nlohmann::json j = {{"service", s.name}, {"samples", s.samples.size()},
                      {"scrapes", s.scrapes}, {"scrape_failures", s.scrape_failures},
                      {"threads_max", threads_max}, {"fds_max", fds_max}};
  if (last != nullptr) {
    j.update({{"rss_kb_first", first->rss_kb}, {"rss_kb_last", last->rss_kb},
              {"threads_last", last->threads}, {"fds_last", last->fds},
              {"lived_s", s.samples.back().first - s.started_s}});
  }
  if (at_minute != nullptr) {
    j.update({{"rss_kb_at_1min", at_minute->rss_kb}, {"rss_kb_max_after_1min", rss_max},
              {"rss_growth_kb_after_1min", rss_max - at_minute->rss_kb},
              {"threads_at_1min", at_minute->threads}, {"fds_at_1min", at_minute->fds}});
  }
  return j;
}

nlohmann::json Soak::Judge(const nlohmann::json& plant, const std::vector<process::Stall>& stalls) {
  const plant::Record rec = plant::ReadRecordFile(plant_record());
  struct Miss {
    std::int64_t start_ns;
    bool explained;
  };
  std::vector<Miss> misses;
  int unexplained = 0, explained = 0;
  for (const plant::RecordedMiss& m : plant::MissedPeriods(rec, kPeriodNs)) {
    const std::int64_t n = m.skipped ? m.periods_skipped : 1;
    const bool e = process::LongestStallWithin(stalls, m.start_ns, m.start_ns + kPeriodNs) >= kPeriodNs / 2;
    for (std::int64_t i = 0; i < n; ++i) misses.push_back({m.start_ns + i * kPeriodNs, e});
    (e ? explained : unexplained) += static_cast<int>(n);
  }
  nlohmann::json per_kill = nlohmann::json::array();
  std::vector<int> missed;
  for (std::size_t i = 0; i < kills_ns_.size(); ++i) {
    const std::int64_t k = kills_ns_[i];
    int m = 0, e = 0;
    for (const Miss& x : misses) {
      if (x.start_ns + kPeriodNs > k && x.start_ns < k + 1'000'000'000) (x.explained ? e : m) += 1;
    }
    per_kill.push_back({{"at_s", kills_s_[i]}, {"missed", m}, {"in_stalls", e}});
    missed.push_back(m);
  }
  std::sort(missed.begin(), missed.end());
  nlohmann::json services = nlohmann::json::array();
  bool flat = true;
  for (const auto& s : services_) {
    nlohmann::json m = Memory(*s);
    if (!s->controller && m.contains("rss_growth_kb_after_1min")) {
      flat = flat && m["rss_growth_kb_after_1min"].get<long>() <= 1024;
    }
    services.push_back(std::move(m));
  }
  const bool upright = !plant.value("fallen", true);
  const int max_missed = missed.empty() ? 0 : missed.back();
  return {{"duration_s", o_.duration_s},
          {"kills", kills_ns_.size()},
          {"swaps", swaps_},
          {"upright", upright},
          {"missed_per_kill", {{"p50", missed.empty() ? 0 : missed[missed.size() / 2]}, {"max", max_missed}}},
          {"per_kill", per_kill},
          {"unexplained_misses", unexplained},
          {"misses_in_stalls", explained},
          {"stalls", stalls.size()},
          {"memory_flat", flat},
          {"services", services},
          {"plant", plant},
          {"passed", upright && max_missed <= 1 && flat}};
}

void Soak::Print(const nlohmann::json& v) const {
  if (o_.json) {
    std::cout << v.dump() << std::endl;
    return;
  }
  std::printf("soak       %.0f s, plant %s, controllers %s: the bicycle %s\n", o_.duration_s,
              o_.plant_mw.c_str(), o_.controller_mw.c_str(), v["upright"].get<bool>() ? "stayed up" : "FELL");
  std::printf("kills      %zu (the controller in charge, kill -9, restarted %.0f s later plain): "
              "missed periods per kill p50 %d max %d\n",
              v["kills"].get<std::size_t>(), o_.restart_after_s, v["missed_per_kill"]["p50"].get<int>(),
              v["missed_per_kill"]["max"].get<int>());
  std::printf("swaps      %d live gain swaps\n", v["swaps"].get<int>());
  std::printf("misses     %d no stall explains, %d in machine stalls (%zu stalls seen)\n",
              v["unexplained_misses"].get<int>(), v["misses_in_stalls"].get<int>(),
              v["stalls"].get<std::size_t>());
  for (const auto& s : v["services"]) {
    if (!s.contains("rss_kb_at_1min")) continue;
    std::printf("memory     %-13s %6.1f MB after 1 min, %+.2f MB at most since, threads %d, fds %d, "
                "scrapes %d (%d failed)\n",
                s["service"].get<std::string>().c_str(), s["rss_kb_at_1min"].get<double>() / 1024,
                s["rss_growth_kb_after_1min"].get<double>() / 1024, s["threads_max"].get<int>(),
                s["fds_max"].get<int>(), s["scrapes"].get<int>(), s["scrape_failures"].get<int>());
  }
  std::printf("verdict    %s\n", v["passed"].get<bool>() ? "passed" : "FAILED");
}

}  // namespace

Subcommand AddSoak(CLI::App& riderless) {
  auto o = std::make_shared<SoakOptions>();
  CLI::App* soak = riderless.add_subcommand(
      "soak",
      "a long real-time run with a primary and a standby: the controller in charge killed and "
      "restarted, live gain swaps, metrics scraped; missed periods per kill, memory over time");
  soak->footer(
      "Exit status: 0 the bicycle stayed up, no kill cost more than one missed period outside "
      "a machine stall, and the plant's and monitor's resident memory grew by at most 1 MB "
      "after their first minute; 1 otherwise; 2 usage.");
  const auto mw = CLI::IsMember({"fastdds", "cyclonedds"});
  soak->add_option("--duration", o->duration_s, "seconds")->capture_default_str()->check(CLI::PositiveNumber);
  soak->add_option("--kill-every", o->kill_every_s, "kill -9 the controller in charge every S seconds")
      ->capture_default_str()->check(CLI::PositiveNumber);
  soak->add_option("--restart-after", o->restart_after_s, "restart the killed controller S seconds later")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  soak->add_option("--swap-every", o->swap_every_s, "swap the gain schedule every S seconds")
      ->capture_default_str()->check(CLI::PositiveNumber);
  soak->add_option("--plant-middleware", o->plant_mw, "fastdds | cyclonedds")->check(mw)->capture_default_str();
  soak->add_option("--controller-middleware", o->controller_mw, "fastdds | cyclonedds")->check(mw)->capture_default_str();
  soak->add_option("--domain", o->domain, "DDS domain id (default: $RIDERLESS_DOMAIN, else 0)")
      ->envname("RIDERLESS_DOMAIN")
      ->check(CLI::Range(0, bus::kMaxDomainId));
  soak->add_option("--out", o->out, "write every service's memory, threads, open files and metrics size each second to this CSV");
  soak->add_flag("--rt", o->rt, "every service at SCHED_FIFO (as root)");
  soak->add_flag("--json", o->json, "one JSON object instead of the lines");
  return {soak, [o] {
            process::InstallShutdownHandlers();
            Soak s(*o);
            return s.Run();
          }};
}

}  // namespace riderless::tools
