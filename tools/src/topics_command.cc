// riderless topics: what is on the domain, from the DDS built-in discovery topics.

#include "subcommand.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/bus/discovery.h"

namespace riderless::tools {
namespace {

struct TopicsOptions {
  bus::BusOptions bus;
  // Fast DDS 2.9 participants may answer a newcomer only at their next periodic announcement
  // (every 3 s by default): measured, a Fast DDS plant was missed in 2 of 5 listens of 2.5 s
  // through Fast DDS and in none of 6 of 4 s.
  double listen_s = 4;
  bool json = false;
};

int Run(const TopicsOptions& o) {
  bus::DomainSnapshot snap;
  try {
    snap = bus::Discover(o.bus, std::chrono::milliseconds(static_cast<long>(o.listen_s * 1000)));
  } catch (const bus::BusError& e) {
    std::cerr << "riderless topics: error: " << e.what() << "\n";
    return 4;
  }
  std::map<std::string, const bus::DiscoveredParticipant*> by_prefix;
  for (const auto& p : snap.participants) by_prefix[p.guid_prefix] = &p;
  // topic → type and its endpoints, writers first.
  std::map<std::string, std::vector<const bus::DiscoveredEndpoint*>> topics;
  for (const auto& e : snap.endpoints) topics[e.topic].push_back(&e);
  const auto who = [&](const bus::DiscoveredEndpoint& e) {
    auto it = by_prefix.find(e.guid_prefix);
    return it == by_prefix.end() ? nullptr : it->second;
  };
  if (o.json) {
    nlohmann::ordered_json j;
    j["domain"] = o.bus.domain_id;
    j["participants"] = nlohmann::ordered_json::array();
    for (const auto& p : snap.participants) {
      j["participants"].push_back({{"guid_prefix", p.guid_prefix}, {"name", p.name}, {"vendor", p.vendor}});
    }
    j["topics"] = nlohmann::ordered_json::array();
    for (auto& [name, eps] : topics) {
      nlohmann::ordered_json t = {{"topic", name}, {"type", eps.front()->type},
                                  {"writers", nlohmann::ordered_json::array()},
                                  {"readers", nlohmann::ordered_json::array()}};
      for (const auto* e : eps) {
        const auto* p = who(*e);
        t[e->writer ? "writers" : "readers"].push_back(
            {{"participant", p ? p->name : ""}, {"vendor", p ? p->vendor : ""},
             {"guid_prefix", e->guid_prefix}, {"type", e->type},
             {"reliability", e->reliability}, {"durability", e->durability}});
      }
      j["topics"].push_back(std::move(t));
    }
    std::cout << j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << std::endl;
    return 0;
  }
  std::cout << "domain " << o.bus.domain_id << ": " << snap.participants.size()
            << " participant(s), " << topics.size() << " topic(s) (listened "
            << o.listen_s << " s through " << bus::ToString(o.bus.middleware) << ")\n";
  for (auto& [name, eps] : topics) {
    std::stable_sort(eps.begin(), eps.end(), [](auto* a, auto* b) { return a->writer > b->writer; });
    std::cout << "\n" << name << "  [" << eps.front()->type << "]\n";
    for (const auto* e : eps) {
      const auto* p = who(*e);
      std::string label = p && !p->name.empty() ? p->name : e->guid_prefix;
      std::cout << "  " << (e->writer ? "writer " : "reader ") << label;
      for (std::size_t pad = label.size(); pad < 28; ++pad) std::cout << ' ';
      std::cout << " " << (p ? p->vendor : "?") << ", " << e->reliability << ", " << e->durability;
      if (e->type != eps.front()->type) std::cout << ", type " << e->type;
      std::cout << "\n";
    }
  }
  return 0;
}

}  // namespace

Subcommand AddTopics(CLI::App& app) {
  auto o = std::make_shared<TopicsOptions>();
  CLI::App* topics = app.add_subcommand(
      "topics",
      "what is on the domain, from the DDS built-in discovery topics: every topic with its "
      "type, and each writer and reader with its process, vendor and QoS (any DDS "
      "participant, not only ours). Exit status: 0, 2 usage, 4 the bus failed.");
  topics->add_option("--listen", o->listen_s, "seconds to listen to discovery")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  topics->add_flag("--json", o->json, "one JSON object: {participants: [...], topics: [...]}");
  bus::AddBusOptions(*topics, o->bus, "operator");
  return {topics, [o] { return Run(*o); }};
}

}  // namespace riderless::tools
