/* The raw-API floor: what each vendor does on its own for the bench's round trip. Shared by
 * the Cyclone DDS program (C, C API) and the Fast DDS one (C++, DDS API): the command line,
 * the periodic loop and the output are the same for both, so that the two programs differ
 * only in the calls into the vendor — which is what they measure.
 *
 *   riderless-raw-<vendor> ping --domain D [--period-us P] [--cycles N] [--warmup W]
 *                               [--discovery-timeout S]
 *   riderless-raw-<vendor> pong --domain D [--duration S]
 *
 * The ping wakes at start + k·period (clock_nanosleep, TIMER_ABSTIME, CLOCK_MONOTONIC),
 * writes a State (topic "riderless/state"), and waits until the next wake-up for the Command
 * (topic "riderless/command") that echoes its sequence number; the pong answers each State
 * at once. Types, topic names and QoS (best-effort, volatile, keep-last-1, the 10 ms deadline,
 * plain CDR) are the bus's; the network is loopback, unicast only. After the last cycle the
 * ping prints one line per measured cycle on stdout: the round trip in ns, or -1 (no answer
 * before the next period). Exit 0; 1 when no pong answered; 2 for a usage error.
 *
 * Plain C so that the Cyclone program is the C API and nothing else. Not installed: a
 * measurement tool that riderless-bench runs beside ddsperf. */

#ifndef RIDERLESS_BENCH_RAW_PING_PONG_H_
#define RIDERLESS_BENCH_RAW_PING_PONG_H_

#include <errno.h>
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef __cplusplus
extern "C" {
#endif

struct raw_options {
  int ping; /* 1: ping, 0: pong */
  int domain;
  int64_t period_ns;
  int cycles;
  int warmup;
  double discovery_timeout_s;
  double duration_s; /* pong: 0 = until killed */
};

static inline int64_t raw_now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static inline void raw_sleep_until(int64_t t_ns) {
  struct timespec ts;
  ts.tv_sec = t_ns / 1000000000;
  ts.tv_nsec = t_ns % 1000000000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
  }
}

static inline int raw_usage(const char* prog, const char* what) {
  fprintf(stderr,
          "%s: %s\nusage: %s ping --domain D [--period-us P] [--cycles N] [--warmup W] "
          "[--discovery-timeout S]\n       %s pong --domain D [--duration S]\n",
          prog, what, prog, prog);
  return 2;
}

/* Parses argv into *o; returns 0, or the exit code of a usage error (message printed). */
static inline int raw_parse(int argc, char** argv, struct raw_options* o) {
  static const struct option longopts[] = {{"domain", required_argument, 0, 'd'},
                                           {"period-us", required_argument, 0, 'p'},
                                           {"cycles", required_argument, 0, 'n'},
                                           {"warmup", required_argument, 0, 'w'},
                                           {"discovery-timeout", required_argument, 0, 't'},
                                           {"duration", required_argument, 0, 'D'},
                                           {0, 0, 0, 0}};
  const char* prog = argv[0];
  char* end = NULL;
  int c;
  memset(o, 0, sizeof *o);
  o->domain = -1;
  o->period_ns = 10000000;
  o->cycles = 1000;
  o->warmup = 100;
  o->discovery_timeout_s = 20;
  if (argc < 2) return raw_usage(prog, "missing the role (ping or pong)");
  if (strcmp(argv[1], "ping") == 0) {
    o->ping = 1;
  } else if (strcmp(argv[1], "pong") != 0) {
    return raw_usage(prog, "the role must be ping or pong");
  }
  optind = 2;
  while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
    errno = 0;
    switch (c) {
      case 'd': o->domain = (int)strtol(optarg, &end, 10); break;
      case 'p': o->period_ns = 1000 * (int64_t)strtoll(optarg, &end, 10); break;
      case 'n': o->cycles = (int)strtol(optarg, &end, 10); break;
      case 'w': o->warmup = (int)strtol(optarg, &end, 10); break;
      case 't': o->discovery_timeout_s = strtod(optarg, &end); break;
      case 'D': o->duration_s = strtod(optarg, &end); break;
      default: return raw_usage(prog, "unknown option");
    }
    if (errno != 0 || end == optarg || *end != '\0') return raw_usage(prog, "not a number");
  }
  if (o->domain < 0 || o->domain > 232) return raw_usage(prog, "--domain must be in 0..232");
  if (o->period_ns < 50000 || o->period_ns > 10000000000LL) {
    return raw_usage(prog, "--period-us must be in 50..10000000");
  }
  if (o->cycles < 1 || o->cycles > 10000000 || o->warmup < 0 || o->warmup > 1000000) {
    return raw_usage(prog, "--cycles must be in 1..10000000 and --warmup in 0..1000000");
  }
  if (!(o->discovery_timeout_s > 0) || o->duration_s < 0) {
    return raw_usage(prog, "--discovery-timeout must be > 0 and --duration >= 0");
  }
  return 0;
}

/* Prints the measured round trips (ns, -1: none), one per line. */
static inline void raw_print(const int64_t* rtt_ns, int n) {
  int i;
  for (i = 0; i < n; ++i) printf("%lld\n", (long long)rtt_ns[i]);
  fflush(stdout);
}

#ifdef __cplusplus
}
#endif

#endif /* RIDERLESS_BENCH_RAW_PING_PONG_H_ */
