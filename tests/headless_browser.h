#pragma once

// Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
// NUL-terminated JSON messages, the browser reads fd 3 and writes fd 4), for tests of the
// live page: no websocket client, no port, nothing but the browser Debian ships.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riderless::testing {

class HeadlessBrowser {
 public:
  /// Finds chromium on PATH; available() is false when there is none (the test then skips).
  HeadlessBrowser() {
    for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
      if (access(c, X_OK) == 0) path_ = c;
    }
  }
  ~HeadlessBrowser() { Close(); }
  bool available() const { return !path_.empty(); }

  void Start(const std::string& profile_dir) {
    int to[2], from[2];
    if (pipe2(to, O_CLOEXEC) != 0 || pipe2(from, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      // Via fds above 4 first: a pipe end may itself be 3 or 4.
      const int r = fcntl(to[0], F_DUPFD, 10), w = fcntl(from[1], F_DUPFD, 10);
      dup2(r, 3);
      dup2(w, 4);
      fcntl(3, F_SETFD, 0);
      fcntl(4, F_SETFD, 0);
      const int null = open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      const std::string profile = "--user-data-dir=" + profile_dir;
      execl(path_.c_str(), path_.c_str(), "--headless", "--no-sandbox", "--disable-gpu",
            "--remote-debugging-pipe", "--window-size=1280,900", "--no-first-run",
            "--disable-extensions", "--disable-background-networking", profile.c_str(),
            "about:blank", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(to[0]);
    close(from[1]);
    signal(SIGPIPE, SIG_IGN);  // a browser that died is an error answer, not our death
    out_ = to[1];
    in_ = from[0];
  }

  /// Sends one command and returns its result (events in between are passed over). Throws
  /// on an error answer or when nothing comes within `timeout`.
  nlohmann::json Call(const std::string& method, nlohmann::json params = nlohmann::json::object(),
                      const std::string& session = "",
                      std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    nlohmann::json m = {{"id", ++id_}, {"method", method}, {"params", std::move(params)}};
    if (!session.empty()) m["sessionId"] = session;
    const std::string text = m.dump() + '\0';
    if (write(out_, text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
      throw std::runtime_error("writing to chromium failed");
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto nul = buffer_.find('\0');
      if (nul != std::string::npos) {
        auto reply = nlohmann::json::parse(buffer_.substr(0, nul), nullptr, false);
        buffer_.erase(0, nul + 1);
        if (reply.is_object() && reply.value("id", -1) == id_) {
          if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
          return reply["result"];
        }
        continue;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error(method + ": no answer from chromium");
      pollfd p{in_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buf[65536];
      const ssize_t n = read(in_, buf, sizeof buf);
      if (n <= 0) throw std::runtime_error(method + ": chromium closed the pipe");
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
  }

  /// Opens `url` in a new page; returns the session to address it by.
  std::string Open(const std::string& url) {
    const auto target = Call("Target.createTarget", {{"url", url}});
    const auto attached = Call("Target.attachToTarget",
                               {{"targetId", target["targetId"]}, {"flatten", true}});
    return attached["sessionId"];
  }

  /// A JavaScript expression's value in the page.
  nlohmann::json Evaluate(const std::string& session, const std::string& expression) {
    const auto r = Call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}},
                        session);
    return r["result"].value("value", nlohmann::json(nullptr));
  }

  /// A PNG of the page's area `clip` {x, y, width, height}, base64 as the protocol gives it.
  std::string Screenshot(const std::string& session, const nlohmann::json& clip) {
    nlohmann::json c = clip;
    c["scale"] = 1;
    return Call("Page.captureScreenshot", {{"format", "png"}, {"clip", c}}, session)["data"];
  }

  void Close() {
    if (pid_ <= 0) return;
    try {
      Call("Browser.close", nlohmann::json::object(), "", std::chrono::seconds(5));
    } catch (const std::exception&) {
    }
    for (int i = 0; i < 50 && waitpid(pid_, nullptr, WNOHANG) == 0; ++i) usleep(100'000);
    if (waitpid(pid_, nullptr, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(in_);
    close(out_);
    pid_ = -1;
  }

 private:
  std::string path_;
  pid_t pid_ = -1;
  int in_ = -1, out_ = -1;
  int id_ = 0;
  std::string buffer_;
};

}  // namespace riderless::testing
