/* The outsider of issue 24, as a user outside the project would write it: a few lines of
 * Cyclone DDS's C API on the types idlc generates from idl/riderless.idl, a command writer
 * answering every State with +1.5 N·m, claiming strength 1000. With "exclusive" its writer has
 * the QoS the command topic had before the plant arbitrated (EXCLUSIVE ownership at strength
 * 1000, the 15 ms deadline and a MANUAL_BY_TOPIC lease of 15 ms); with "shared", the QoS the
 * topic has now (shared ownership, the 15 ms deadline, which the plant's reader requests: a
 * writer offering none does not match it either). Prints {"answered": N, "matched_readers": M} at the end: M is how many command
 * readers its writer matched (an EXCLUSIVE writer matches no SHARED reader).
 *
 *   stock_cyclone_intruder DOMAIN SECONDS exclusive|shared */

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "cyclonedds/riderless.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int sig) {
  (void)sig;
  stop = 1;
}

int main(int argc, char** argv) {
  if (argc != 4 || (strcmp(argv[3], "exclusive") != 0 && strcmp(argv[3], "shared") != 0)) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS exclusive|shared\n", argv[0]);
    return 2;
  }
  signal(SIGINT, on_signal);  /* SIGINT or SIGTERM ends the run: it still says what it did */
  signal(SIGTERM, on_signal);
  const int exclusive = strcmp(argv[3], "exclusive") == 0;
  const dds_time_t end = dds_time() + DDS_SECS(atoi(argv[2]));
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  const dds_entity_t states_topic =
      dds_create_topic(pp, &riderless_msg_State_desc, "riderless/state", NULL, NULL);
  const dds_entity_t command_topic =
      dds_create_topic(pp, &riderless_msg_Command_desc, "riderless/command", NULL, NULL);
  dds_qos_t* rq = dds_create_qos();
  dds_qset_reliability(rq, DDS_RELIABILITY_BEST_EFFORT, 0);
  const dds_entity_t states = dds_create_reader(pp, states_topic, rq, NULL);
  dds_qos_t* wq = dds_create_qos();
  dds_qset_reliability(wq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(wq, DDS_HISTORY_KEEP_LAST, 4);
  dds_qset_deadline(wq, DDS_MSECS(15));
  if (exclusive) {
    dds_qset_ownership(wq, DDS_OWNERSHIP_EXCLUSIVE);
    dds_qset_ownership_strength(wq, 1000);
    dds_qset_liveliness(wq, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(15));
  }
  const dds_entity_t commands = dds_create_writer(pp, command_topic, wq, NULL);
  dds_delete_qos(rq);
  dds_delete_qos(wq);
  if (pp < 0 || states < 0 || commands < 0) {
    fprintf(stderr, "participant/reader/writer failed\n");
    return 3;
  }
  unsigned long long answered = 0;
  int matched = 0;
  while (dds_time() < end && !stop) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    const dds_return_t got = dds_take(states, samples, &info, 1, 1);
    if (got <= 0) {
      dds_sleepfor(DDS_USECS(200));
      continue;
    }
    if (info.valid_data) {
      const riderless_msg_State* s = (const riderless_msg_State*)samples[0];
      riderless_msg_Command c;
      memset(&c, 0, sizeof c);
      c.bicycle_id = s->bicycle_id;
      c.source_id = 666;
      c.state_sequence_number = s->sequence_number;
      c.state_sample_time_ns = s->sample_time_ns;
      c.torque = c.torque_unsaturated = 1.5;
      c.ownership_strength = 1000;
      snprintf(c.schedule_id, sizeof c.schedule_id, "outsider");
      if (dds_write(commands, &c) == DDS_RETCODE_OK) ++answered;
    }
    dds_return_loan(states, samples, got);
    dds_publication_matched_status_t pm;
    if (dds_get_publication_matched_status(commands, &pm) == DDS_RETCODE_OK &&
        (int)pm.current_count > matched) {
      matched = (int)pm.current_count;
    }
  }
  printf("{\"answered\":%llu,\"matched_readers\":%d}\n", answered, matched);
  fflush(stdout);
  dds_delete(pp);
  return 0;
}
