/* A Cyclone DDS robot for the interop tests: carries the camera to each goal nextview's planner
 * publishes, the way a ROS 2 robot on rmw_cyclonedds would, and reports the camera's pose on /tf.
 *
 * In:  rt/nextview/goal_pose  geometry_msgs/PoseStamped (reliable, volatile, keep last 1), the
 *      camera's left optical frame in "world".
 * Out: rt/tf                  tf2_msgs/TFMessage, world -> camera_left_optical at 50 Hz, stamped
 *      with the wall clock (reliable, volatile, keep last 100).
 *      rt/nextview/move_result nextview_msgs/MoveResult on each arrival, only with --move-result
 *      (reliable, volatile, keep last 10): without it the camera must see arrival in the pose.
 *
 * A move interpolates the position linearly and the rotation by slerp over
 * max(1 s, distance / 0.3 m/s, angle / 1 rad/s), so every move takes a second or more, then
 * holds the goal exactly. A goal that arrives during a move starts from where the camera is.
 *
 * Usage: robot_peer [--move-result] DOMAIN_ID X Y Z QX QY QZ QW [TIMEOUT_S]
 *        (the start pose; TIMEOUT_S defaults to 600)
 * Prints one line per goal and per arrival on stdout.
 * Exit: 0 after TIMEOUT_S or on SIGTERM/SIGINT, 1 on a bad command line or a DDS set-up error. */
#include "dds/dds.h"
#include "ros2_robot.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define TF_PERIOD_NS 20000000L /* 50 Hz */
#define MIN_MOVE_S 1.0
#define LINEAR_SPEED_M_S 0.3
#define ANGULAR_SPEED_RAD_S 1.0
#define WORLD_FRAME "world"
#define CAMERA_FRAME "camera_left_optical"

typedef struct { double x, y, z; } vec3;
typedef struct { double x, y, z, w; } quat;
typedef struct { vec3 p; quat q; } pose;

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int signal) { (void)signal; stop_requested = 1; }

static double seconds_of(const struct timespec *t) { return (double)t->tv_sec + 1e-9 * (double)t->tv_nsec; }

static double monotonic_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return seconds_of(&t);
}

static builtin_interfaces_msg_dds__Time_ wall_clock_stamp(void) {
  struct timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  builtin_interfaces_msg_dds__Time_ stamp = {(int32_t)t.tv_sec, (uint32_t)t.tv_nsec};
  return stamp;
}

/* ---- rotations ---- */

static double quat_dot(quat a, quat b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

/* false when q has no direction (zero or not finite); otherwise q becomes unit. */
static bool quat_normalize(quat *q) {
  const double n = sqrt(quat_dot(*q, *q));
  if (!isfinite(n) || n < 1e-9) return false;
  q->x /= n, q->y /= n, q->z /= n, q->w /= n;
  return true;
}

/* The rotation angle from a to b (unit quaternions), in [0, pi]. */
static double quat_angle(quat a, quat b) {
  const double d = fabs(quat_dot(a, b));
  return 2.0 * acos(d > 1.0 ? 1.0 : d);
}

/* Shortest-arc spherical interpolation between unit quaternions, t in [0, 1]. */
static quat quat_slerp(quat a, quat b, double t) {
  double d = quat_dot(a, b);
  if (d < 0.0) { /* q and -q are one rotation: take the shorter way */
    b.x = -b.x, b.y = -b.y, b.z = -b.z, b.w = -b.w;
    d = -d;
  }
  double wa = 1.0 - t, wb = t;
  if (d < 0.9995) { /* otherwise nearly parallel: a normalized lerp is exact to rounding */
    const double theta = acos(d), s = sin(theta);
    wa = sin((1.0 - t) * theta) / s;
    wb = sin(t * theta) / s;
  }
  quat q = {wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w};
  quat_normalize(&q);
  return q;
}

static double distance(vec3 a, vec3 b) {
  return sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

static vec3 lerp(vec3 a, vec3 b, double t) {
  vec3 p = {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
  return p;
}

/* ---- the motion ---- */

typedef struct {
  pose current;
  bool moving;
  pose from, to;
  double start_s, duration_s;
  unsigned goal_count;
  builtin_interfaces_msg_dds__Time_ goal_stamp;
} robot;

static void start_move(robot *r, pose goal, builtin_interfaces_msg_dds__Time_ goal_stamp, double now_s) {
  const double d = distance(r->current.p, goal.p), angle = quat_angle(r->current.q, goal.q);
  double duration = MIN_MOVE_S;
  if (d / LINEAR_SPEED_M_S > duration) duration = d / LINEAR_SPEED_M_S;
  if (angle / ANGULAR_SPEED_RAD_S > duration) duration = angle / ANGULAR_SPEED_RAD_S;
  r->from = r->current;
  r->to = goal;
  r->start_s = now_s;
  r->duration_s = duration;
  r->goal_stamp = goal_stamp;
  printf("robot_peer: goal %u (stamp %d.%09u) at (%.4f %.4f %.4f) (%.4f %.4f %.4f %.4f)%s: %.4f m, %.4f rad, %.2f s\n",
         r->goal_count, goal_stamp.sec, goal_stamp.nanosec, goal.p.x, goal.p.y, goal.p.z, goal.q.x, goal.q.y,
         goal.q.z, goal.q.w, r->moving ? " while moving" : "", d, angle, duration);
  fflush(stdout);
  r->moving = true;
}

/* Advances the camera to now_s; true when this step arrived at the goal. */
static bool step(robot *r, double now_s) {
  if (!r->moving) return false;
  const double t = (now_s - r->start_s) / r->duration_s;
  if (t >= 1.0) {
    r->current = r->to; /* exactly the goal, not the last interpolated pose */
    r->moving = false;
    printf("robot_peer: arrived at goal %u after %.3f s\n", r->goal_count, now_s - r->start_s);
    fflush(stdout);
    return true;
  }
  r->current.p = lerp(r->from.p, r->to.p, t);
  r->current.q = quat_slerp(r->from.q, r->to.q, t);
  return false;
}

/* ---- DDS ---- */

static dds_qos_t *reliable_volatile_qos(int32_t depth) {
  dds_qos_t *qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  return qos;
}

typedef struct {
  dds_entity_t participant, goal_reader, tf_writer, move_result_writer;
} endpoints;

static dds_entity_t check(dds_entity_t entity, const char *what) {
  if (entity < 0) fprintf(stderr, "robot_peer: cannot create %s: %s\n", what, dds_strretcode(-entity));
  return entity;
}

static bool create_endpoints(dds_domainid_t domain, bool move_result, endpoints *e) {
  memset(e, 0, sizeof *e);
  e->participant = check(dds_create_participant(domain, NULL, NULL), "participant");
  if (e->participant < 0) return false;
  const dds_entity_t goal_topic = check(
      dds_create_topic(e->participant, &geometry_msgs_msg_dds__PoseStamped__desc, "rt/nextview/goal_pose", NULL, NULL),
      "topic rt/nextview/goal_pose");
  const dds_entity_t tf_topic =
      check(dds_create_topic(e->participant, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", NULL, NULL), "topic rt/tf");
  if (goal_topic < 0 || tf_topic < 0) return false;
  dds_qos_t *goal_qos = reliable_volatile_qos(1), *tf_qos = reliable_volatile_qos(100);
  e->goal_reader = check(dds_create_reader(e->participant, goal_topic, goal_qos, NULL), "goal_pose reader");
  e->tf_writer = check(dds_create_writer(e->participant, tf_topic, tf_qos, NULL), "tf writer");
  dds_delete_qos(goal_qos);
  dds_delete_qos(tf_qos);
  if (e->goal_reader < 0 || e->tf_writer < 0) return false;
  if (move_result) {
    const dds_entity_t topic = check(dds_create_topic(e->participant, &nextview_msgs_msg_dds__MoveResult__desc,
                                                      "rt/nextview/move_result", NULL, NULL),
                                     "topic rt/nextview/move_result");
    if (topic < 0) return false;
    dds_qos_t *qos = reliable_volatile_qos(10);
    e->move_result_writer = check(dds_create_writer(e->participant, topic, qos, NULL), "move_result writer");
    dds_delete_qos(qos);
    if (e->move_result_writer < 0) return false;
  }
  return true;
}

static void publish_tf(const endpoints *e, const pose *camera) {
  geometry_msgs_msg_dds__TransformStamped_ transform;
  memset(&transform, 0, sizeof transform);
  transform.header.stamp = wall_clock_stamp();
  transform.header.frame_id = WORLD_FRAME;
  transform.child_frame_id = CAMERA_FRAME;
  transform.transform.translation.x = camera->p.x;
  transform.transform.translation.y = camera->p.y;
  transform.transform.translation.z = camera->p.z;
  transform.transform.rotation.x = camera->q.x;
  transform.transform.rotation.y = camera->q.y;
  transform.transform.rotation.z = camera->q.z;
  transform.transform.rotation.w = camera->q.w;
  tf2_msgs_msg_dds__TFMessage_ message;
  memset(&message, 0, sizeof message);
  message.transforms._buffer = &transform;
  message.transforms._length = message.transforms._maximum = 1;
  message.transforms._release = false;
  const dds_return_t rc = dds_write(e->tf_writer, &message);
  if (rc < 0) fprintf(stderr, "robot_peer: tf write: %s\n", dds_strretcode(-rc));
}

static void publish_move_result(const endpoints *e, builtin_interfaces_msg_dds__Time_ goal_stamp, bool success,
                                const char *message) {
  if (e->move_result_writer <= 0) return;
  nextview_msgs_msg_dds__MoveResult_ result;
  memset(&result, 0, sizeof result);
  result.header.stamp = wall_clock_stamp();
  result.header.frame_id = WORLD_FRAME;
  result.goal_sequence = 0; /* this robot reads only goal_pose: the camera matches by goal_stamp */
  result.goal_stamp = goal_stamp;
  result.success = success;
  result.message = (char *)message;
  const dds_return_t rc = dds_write(e->move_result_writer, &result);
  if (rc < 0) fprintf(stderr, "robot_peer: move_result write: %s\n", dds_strretcode(-rc));
}

/* A goal as a pose; NULL, or why no robot should move there. */
static const char *goal_pose_of(const geometry_msgs_msg_dds__PoseStamped_ *goal, pose *out) {
  if (goal->header.frame_id == NULL || strcmp(goal->header.frame_id, WORLD_FRAME) != 0)
    return "not in frame " WORLD_FRAME;
  const geometry_msgs_msg_dds__Point_ *p = &goal->pose.position;
  const geometry_msgs_msg_dds__Quaternion_ *q = &goal->pose.orientation;
  out->p = (vec3){p->x, p->y, p->z};
  out->q = (quat){q->x, q->y, q->z, q->w};
  if (!isfinite(p->x) || !isfinite(p->y) || !isfinite(p->z)) return "position not finite";
  if (!quat_normalize(&out->q)) return "orientation not a rotation";
  return NULL;
}

/* Takes the goals that came in; each starts a move from where the camera is now. */
static void take_goals(const endpoints *e, robot *r, double now_s) {
  for (;;) {
    void *samples[1] = {NULL};
    dds_sample_info_t infos[1];
    const dds_return_t n = dds_take(e->goal_reader, samples, infos, 1, 1);
    if (n <= 0) return;
    if (infos[0].valid_data) {
      const geometry_msgs_msg_dds__PoseStamped_ *goal = samples[0];
      const builtin_interfaces_msg_dds__Time_ stamp = goal->header.stamp;
      pose target;
      ++r->goal_count;
      const char *why_not = goal_pose_of(goal, &target);
      if (why_not == NULL) {
        start_move(r, target, stamp, now_s);
      } else {
        printf("robot_peer: goal %u ignored: %s\n", r->goal_count, why_not);
        fflush(stdout);
        publish_move_result(e, stamp, false, why_not);
      }
    }
    dds_return_loan(e->goal_reader, samples, n);
  }
}

/* ---- the command line ---- */

static bool parse_double(const char *text, double *out) {
  char *end = NULL;
  errno = 0;
  *out = strtod(text, &end);
  return errno == 0 && end != text && *end == '\0' && isfinite(*out);
}

static int usage(void) {
  fprintf(stderr, "usage: robot_peer [--move-result] DOMAIN_ID X Y Z QX QY QZ QW [TIMEOUT_S]\n");
  return 1;
}

int main(int argc, char **argv) {
  bool move_result = false;
  const char *args[10];
  int n_args = 0;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--move-result") == 0) {
      move_result = true;
    } else if (n_args < 10) {
      args[n_args++] = argv[i];
    } else {
      return usage();
    }
  }
  if (n_args != 8 && n_args != 9) return usage();
  double v[9] = {0, 0, 0, 0, 0, 0, 0, 0, 600.0};
  for (int i = 0; i < n_args; ++i) {
    if (!parse_double(args[i], &v[i])) {
      fprintf(stderr, "robot_peer: not a number: %s\n", args[i]);
      return usage();
    }
  }
  if (v[0] < 0 || v[0] > 232 || v[0] != floor(v[0]) || v[8] <= 0) return usage();
  robot r;
  memset(&r, 0, sizeof r);
  r.current.p = (vec3){v[1], v[2], v[3]};
  r.current.q = (quat){v[4], v[5], v[6], v[7]};
  if (!quat_normalize(&r.current.q)) {
    fprintf(stderr, "robot_peer: the start orientation is not a rotation\n");
    return 1;
  }

  struct sigaction action;
  memset(&action, 0, sizeof action);
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, NULL);
  sigaction(SIGINT, &action, NULL);

  endpoints e;
  if (!create_endpoints((dds_domainid_t)v[0], move_result, &e)) {
    if (e.participant > 0) dds_delete(e.participant);
    return 1;
  }
  printf("robot_peer: domain %d, camera at (%.4f %.4f %.4f) (%.4f %.4f %.4f %.4f), /tf at 50 Hz%s, for %.0f s\n",
         (int)v[0], r.current.p.x, r.current.p.y, r.current.p.z, r.current.q.x, r.current.q.y, r.current.q.z,
         r.current.q.w, move_result ? ", move results" : "", v[8]);
  fflush(stdout);

  /* Ticks on absolute times, so the rate holds whatever a tick costs. */
  const double end_s = monotonic_s() + v[8];
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!stop_requested) {
    const double now_s = monotonic_s();
    if (now_s >= end_s) break;
    take_goals(&e, &r, now_s);
    if (step(&r, now_s)) publish_move_result(&e, r.goal_stamp, true, "");
    publish_tf(&e, &r.current);
    next.tv_nsec += TF_PERIOD_NS;
    if (next.tv_nsec >= 1000000000L) next.tv_nsec -= 1000000000L, ++next.tv_sec;
    if (seconds_of(&next) < monotonic_s()) clock_gettime(CLOCK_MONOTONIC, &next); /* stalled: no burst after */
    while (!stop_requested && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR) {
    }
  }
  printf("robot_peer: %s after %u goal(s)\n", stop_requested ? "stopped by signal" : "timed out", r.goal_count);
  fflush(stdout);
  dds_delete(e.participant);
  return 0;
}
