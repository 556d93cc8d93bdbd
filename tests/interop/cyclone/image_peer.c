/* A Cyclone DDS peer for the interop test: waits for a sensor_msgs/Image on
 * rt/<prefix>/from_fastdds, checks its content, then writes one on rt/<prefix>/from_cyclone
 * until the other side has it (it exits when its reader disappears or after a timeout).
 * Usage: image_peer DOMAIN_ID TOPIC_PREFIX
 * Exit: 0 when the image arrived intact and ours was delivered, 1 otherwise. */
#include "dds/dds.h"
#include "ros2_image.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIDTH 64u
#define HEIGHT 48u

static dds_qos_t *ros_default_qos(void) {
  /* rclcpp's default: reliable, volatile, keep last 10. */
  dds_qos_t *qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  return qos;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: image_peer DOMAIN_ID TOPIC_PREFIX\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char in_name[256], out_name[256];
  snprintf(in_name, sizeof in_name, "rt/%s/from_fastdds", argv[2]);
  snprintf(out_name, sizeof out_name, "rt/%s/from_cyclone", argv[2]);

  dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) { fprintf(stderr, "cyclone: create_participant: %s\n", dds_strretcode(-participant)); return 1; }
  dds_qos_t *qos = ros_default_qos();
  dds_entity_t in_topic = dds_create_topic(participant, &sensor_msgs_msg_dds__Image__desc, in_name, NULL, NULL);
  dds_entity_t out_topic = dds_create_topic(participant, &sensor_msgs_msg_dds__Image__desc, out_name, NULL, NULL);
  dds_entity_t reader = dds_create_reader(participant, in_topic, qos, NULL);
  dds_entity_t writer = dds_create_writer(participant, out_topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0 || writer < 0) { fprintf(stderr, "cyclone: cannot create reader/writer\n"); return 1; }

  /* 1. Receive and check. */
  int received_ok = 0;
  for (int i = 0; i < 200 && !received_ok; ++i) {  /* up to 20 s */
    void *samples[1] = {NULL};
    dds_sample_info_t infos[1];
    const dds_return_t n = dds_take(reader, samples, infos, 1, 1);
    if (n > 0 && infos[0].valid_data) {
      const sensor_msgs_msg_dds__Image_ *img = samples[0];
      int ok = img->width == WIDTH && img->height == HEIGHT && strcmp(img->encoding, "rgb8") == 0 &&
               img->step == WIDTH * 3 && img->data._length == WIDTH * HEIGHT * 3 &&
               strcmp(img->header.frame_id, "camera_left_optical") == 0 && img->header.stamp.sec == 1765000000 &&
               img->header.stamp.nanosec == 123456789u;
      for (uint32_t k = 0; ok && k < img->data._length; ++k) ok = img->data._buffer[k] == (uint8_t)(k * 7u);
      printf("cyclone: received %ux%u %s image, content %s\n", img->width, img->height, img->encoding,
             ok ? "intact" : "WRONG");
      received_ok = ok ? 1 : -1;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (received_ok) break;
    dds_sleepfor(DDS_MSECS(100));
  }
  if (received_ok != 1) {
    fprintf(stderr, "cyclone: %s\n", received_ok ? "image content wrong" : "no image from Fast DDS within 20 s");
    dds_delete(participant);
    return 1;
  }

  /* 2. Send ours until the Fast DDS reader has matched and a few samples went out. */
  sensor_msgs_msg_dds__Image_ out;
  memset(&out, 0, sizeof out);
  out.header.stamp.sec = 1765000001;
  out.header.stamp.nanosec = 987654321u;
  out.header.frame_id = "cyclone_frame";
  out.height = HEIGHT;
  out.width = WIDTH;
  out.encoding = "bgr8";
  out.step = WIDTH * 3;
  out.data._length = out.data._maximum = WIDTH * HEIGHT * 3;
  out.data._buffer = malloc(out.data._length);
  out.data._release = false;
  for (uint32_t k = 0; k < out.data._length; ++k) out.data._buffer[k] = (uint8_t)(255u - k % 251u);
  int sent = 0;
  for (int i = 0; i < 200; ++i) {
    dds_publication_matched_status_t matched;
    dds_get_publication_matched_status(writer, &matched);
    if (matched.current_count > 0) {
      dds_write(writer, &out);
      ++sent;
    } else if (sent > 0) {
      break;  /* the Fast DDS side has its sample and left */
    }
    dds_sleepfor(DDS_MSECS(100));
  }
  free(out.data._buffer);
  printf("cyclone: sent %d image(s)\n", sent);
  dds_delete(participant);
  return sent > 0 ? 0 : 1;
}
