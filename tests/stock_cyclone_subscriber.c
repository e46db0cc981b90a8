/* A stock Cyclone DDS subscriber, as a user outside the project would write it: the C API,
 * the types idlc generates from idl/riderless.idl, the default QoS, and the configuration
 * from CYCLONEDDS_URI (the shipped deploy/dds/cyclonedds.xml) — nothing of riderless's own
 * code. Prints each State as one JSON line; exits 0 after COUNT samples, 1 after TIMEOUT s.
 *
 *   stock_cyclone_subscriber DOMAIN COUNT TIMEOUT_S */

#include <stdio.h>
#include <stdlib.h>

#include <dds/dds.h>

#include "cyclonedds/riderless.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN COUNT TIMEOUT_S\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const int count = atoi(argv[2]);
  const dds_time_t deadline = dds_time() + DDS_SECS(atoi(argv[3]));
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "participant: %s\n", dds_strretcode(pp));
    return 3;
  }
  const dds_entity_t topic =
      dds_create_topic(pp, &riderless_msg_State_desc, "riderless/state", NULL, NULL);
  const dds_entity_t reader = dds_create_reader(pp, topic, NULL, NULL);
  if (topic < 0 || reader < 0) {
    fprintf(stderr, "topic/reader failed\n");
    return 3;
  }
  int n = 0;
  while (n < count && dds_time() < deadline) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    const dds_return_t got = dds_take(reader, samples, &info, 1, 1);
    if (got <= 0) {
      dds_sleepfor(DDS_MSECS(5));
      continue;
    }
    if (info.valid_data) {
      const riderless_msg_State* s = (const riderless_msg_State*)samples[0];
      printf("{\"bicycle_id\":%u,\"sequence_number\":%llu,\"phi\":%.9g,\"speed\":%.9g,"
             "\"model_name\":\"%s\"}\n",
             s->bicycle_id, (unsigned long long)s->sequence_number, s->phi, s->speed,
             s->model_name);
      ++n;
    }
    dds_return_loan(reader, samples, got);
  }
  fflush(stdout);
  dds_delete(pp);
  return n >= count ? 0 : 1;
}
