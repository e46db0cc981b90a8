#include "fleet_alias.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "riderless/process/child_process.h"

namespace riderless::bench {

int ExecFleetBenchIfAsked(int argc, char** argv) {
  std::vector<std::string> args;
  bool fleet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--fleet") {
      args.emplace_back("--bicycles");
      fleet = true;
    } else if (a.rfind("--fleet=", 0) == 0) {
      args.emplace_back("--bicycles=" + std::string(a.substr(8)));
      fleet = true;
    } else {
      args.emplace_back(a);
    }
  }
  if (!fleet) return 0;
  const std::string program = process::ExecutableDir() + "/riderless-bench-fleet";
  std::vector<char*> exec_argv = {const_cast<char*>(program.c_str())};
  for (auto& a : args) exec_argv.push_back(a.data());
  exec_argv.push_back(nullptr);
  ::execv(program.c_str(), exec_argv.data());
  std::cerr << "riderless-bench: error: --fleet runs " << program << ": " << std::strerror(errno)
            << "\n";
  return 1;
}

}  // namespace riderless::bench
