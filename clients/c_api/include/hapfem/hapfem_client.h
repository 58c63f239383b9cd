/* hapfem client library, C API (docs/CLIENTS.md).
 *
 * One session with hapfemd: connect, send probe poses, read the newest contact model, the
 * surface mesh and vertex frames, send commands. The session runs its network work on a
 * thread of its own; every function here may be called from any thread. No function throws
 * or aborts: each returns a status (HAPFEM_OK or a negative HAPFEM_E_* code), and
 * hapfem_last_error() says what went wrong on the calling thread, in English.
 *
 * Units are SI: metres, newtons, seconds; times are nanoseconds of the monotonic clock that
 * hapfem_now_ns() reads. Positions and forces are in the server's world frame; quaternions
 * are (w, x, y, z), rotating body to world; 3x3 matrices are row-major.
 *
 * Link: `pkg-config --cflags --libs hapfem_client`, or hapfem::c_api from CMake's
 * find_package(hapfem) (docs/CLIENTS.md). Minimal use:
 *
 *   hapfem_config config;
 *   hapfem_config_default(&config);              // 127.0.0.1:47600, haptic, 3.3 N, 400 N/m
 *   hapfem_session* session = NULL;
 *   if (hapfem_open(&config, 6000, &session) != HAPFEM_OK) {
 *     puts(hapfem_last_error());
 *     return 1;
 *   }
 *   double p[3] = {0.35, 0.0, 0.07}, q[4] = {1, 0, 0, 0};
 *   uint32_t sequence = 0;
 *   hapfem_send_pose(session, p, q, NULL, &sequence);  // every servo tick
 *   hapfem_contact_model model;
 *   if (hapfem_get_contact_model(session, &model) == HAPFEM_OK)
 *     printf("%.3f N up, for pose %u\n", model.force_n[2], (unsigned)model.pose_sequence);
 *   hapfem_close(session);
 *
 * tests/packaging compiles this use as it stands here.
 */
#ifndef HAPFEM_CLIENT_H_
#define HAPFEM_CLIENT_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define HAPFEM_API __attribute__((visibility("default")))
#else
#define HAPFEM_API
#endif

/* Status codes. */
#define HAPFEM_OK 0
#define HAPFEM_E_ARGUMENT (-1)  /* a null pointer or a value out of range */
#define HAPFEM_E_RESOLVE (-2)   /* the host could not be resolved or reached */
#define HAPFEM_E_REJECTED (-3)  /* the server refused the session (see the error text) */
#define HAPFEM_E_NO_ANSWER (-4) /* no answer within the timeout or the attempts */
#define HAPFEM_E_CLOSED (-5)    /* the session ended (timeout, goodbye, lost control) */
#define HAPFEM_E_NONE_YET (-6)  /* nothing of that kind has arrived yet */
#define HAPFEM_E_TOO_SMALL (-7) /* the caller's buffer is too small (sizes are returned) */
#define HAPFEM_E_INTERNAL (-8)  /* an unexpected failure inside the library */

/* Roles (docs/PROTOCOL.md section 5). */
#define HAPFEM_ROLE_HAPTIC 0   /* sends probe poses, receives a contact model every tick */
#define HAPFEM_ROLE_VIEWER 1   /* receives the mesh and vertex frames */
#define HAPFEM_ROLE_OBSERVER 2 /* receives stats and proxy states */
#define HAPFEM_ROLE_LOAD_TEST 3

/* Commands. */
#define HAPFEM_COMMAND_RESET 0
#define HAPFEM_COMMAND_PAUSE 1
#define HAPFEM_COMMAND_RESUME 2
#define HAPFEM_COMMAND_START_RECORDING 3 /* argument: a file name in the recording folder */
#define HAPFEM_COMMAND_STOP_RECORDING 4
#define HAPFEM_COMMAND_LOAD_SCENE 5 /* argument: a file name in the scene folder */

/* Contact model flags (bits of hapfem_contact_model.flags). */
#define HAPFEM_FLAG_IN_CONTACT 1u
#define HAPFEM_FLAG_CLAMPED 2u
#define HAPFEM_FLAG_RAMPING_DOWN 4u
#define HAPFEM_FLAG_PAUSED 8u
#define HAPFEM_FLAG_RESET_HAPPENED 16u
#define HAPFEM_FLAG_ARMING 32u

typedef struct hapfem_config {
  const char* host;        /* default "127.0.0.1" */
  uint16_t port;           /* default 47600 */
  int role;                /* HAPFEM_ROLE_*, default haptic */
  const char* client_name; /* default "hapfem-c" (at most 64 bytes are sent) */
  /* The device's limits (haptic sessions; the server clamps force and stiffness to them). */
  double max_force_n, max_stiffness_n_per_m, max_damping_n_s_per_m;
  /* Requested stream rates, Hz (0: not wanted). Haptic sessions always get contact models. */
  double proxy_states_hz, vertex_frames_hz, stats_hz;
  int fetch_mesh; /* nonzero: download the surface mesh after connecting */
} hapfem_config;

typedef struct hapfem_session hapfem_session;

/* The newest contact model (docs/PROTOCOL.md "The haptic contract"). */
typedef struct hapfem_contact_model {
  double force_n[3]; /* on the device, at the pose it was computed at */
  double torque_n_m[3];
  double stiffness_n_per_m[9]; /* dF/dx, row-major */
  double pose_position_m[3];   /* the probe position the model was computed at */
  double pose_orientation[4];  /* w, x, y, z */
  double validity_radius_m;    /* render F + K (x - p) while |x - p| is within this */
  int64_t received_ns;         /* hapfem_now_ns() when it arrived */
  int64_t expires_ns;          /* ramp to zero after this (hapfem_now_ns() clock) */
  uint32_t pose_sequence;      /* the pose it answers (hapfem_send_pose's return) */
  uint32_t flags;              /* HAPFEM_FLAG_* */
  uint64_t sim_tick;
  int contact_count;
} hapfem_contact_model;

typedef struct hapfem_status {
  int connected;                         /* 1 while the session is up */
  double tick_rate_hz;                   /* from the server's welcome */
  double rtt_ms;                         /* smoothed round trip */
  double clock_offset_ms;                /* server clock minus local clock */
  uint32_t vertex_count, triangle_count; /* of the surface */
  uint64_t datagrams_sent, datagrams_received, contact_models, frames_completed;
  uint64_t contact_models_lost; /* gaps in the contact-model stream */
} hapfem_status;

/* Fills *config with the defaults above. */
HAPFEM_API void hapfem_config_default(hapfem_config* config);

/* Connects (handshake), waiting up to timeout_ms. On success *session is a new session to
 * close with hapfem_close; on failure *session is NULL. */
HAPFEM_API int hapfem_open(const hapfem_config* config, int timeout_ms, hapfem_session** session);

/* Says goodbye and frees the session. NULL is allowed. */
HAPFEM_API void hapfem_close(hapfem_session* session);

/* Sends the probe's pose (haptic sessions): position_m[3], orientation[4] (w, x, y, z; NULL:
 * identity), velocity_m_per_s[3] (NULL: zero). *sequence (if not NULL) gets the pose's
 * sequence, which the contact models computed at it echo. */
HAPFEM_API int hapfem_send_pose(hapfem_session* session, const double position_m[3],
                                const double orientation[4], const double velocity_m_per_s[3],
                                uint32_t* sequence);

/* The newest contact model; HAPFEM_E_NONE_YET before the first. */
HAPFEM_API int hapfem_get_contact_model(hapfem_session* session, hapfem_contact_model* model);

HAPFEM_API int hapfem_get_status(hapfem_session* session, hapfem_status* status);

/* The surface mesh (fetch_mesh): rest positions (3 floats per vertex) and triangles (3
 * indices each, counter-clockwise seen from outside). *vertex_count and *triangle_count are
 * set to the mesh's sizes; if the buffers hold fewer, HAPFEM_E_TOO_SMALL and nothing else is
 * written (call with NULL buffers and 0 capacities to ask the sizes). */
HAPFEM_API int hapfem_get_mesh(hapfem_session* session, float* positions_m, size_t max_vertices,
                               uint32_t* triangles, size_t max_triangles, size_t* vertex_count,
                               size_t* triangle_count);

/* The newest complete vertex frame: every surface vertex's position (3 floats each) and its
 * frame id. HAPFEM_E_NONE_YET before the first, HAPFEM_E_TOO_SMALL as for the mesh. */
HAPFEM_API int hapfem_get_frame(hapfem_session* session, float* positions_m, size_t max_vertices,
                                uint32_t* frame_id);

/* Sends a command (HAPFEM_COMMAND_*; argument may be NULL) and waits up to timeout_ms for its
 * result. HAPFEM_OK if the server carried it out; HAPFEM_E_REJECTED if it refused (the error
 * text says why); HAPFEM_E_NO_ANSWER if no result came in time. */
HAPFEM_API int hapfem_command(hapfem_session* session, int kind, const char* argument,
                              int timeout_ms);

/* The library's clock, ns (the one received_ns and expires_ns are in). */
HAPFEM_API int64_t hapfem_now_ns(void);

/* What the last failing call on this thread said ("" if none). */
HAPFEM_API const char* hapfem_last_error(void);

/* The library's version and the protocol it speaks: "0.1.0 (protocol 1)". */
HAPFEM_API const char* hapfem_version(void);

/* The device-side renderer (docs/HAPTICS.md): F = F0 + K (x - x0) within the validity radius,
 * never pulling into the surface, cross-faded between models and ramped to zero on expiry,
 * clamped to the device's limits. For the device's servo loop; allocation-free per tick. */
typedef struct hapfem_renderer hapfem_renderer;
HAPFEM_API hapfem_renderer* hapfem_renderer_create(double max_force_n,
                                                   double max_stiffness_n_per_m);
HAPFEM_API void hapfem_renderer_destroy(hapfem_renderer* renderer);
/* Hands the renderer a newer model (call when hapfem_get_contact_model returned a new one). */
HAPFEM_API int hapfem_renderer_set_model(hapfem_renderer* renderer,
                                         const hapfem_contact_model* model);
/* One servo tick: the force to command at device position x_m, time now_ns. */
HAPFEM_API int hapfem_renderer_render(hapfem_renderer* renderer, const double x_m[3],
                                      int64_t now_ns, double force_n[3]);

#ifdef __cplusplus
}
#endif

#endif /* HAPFEM_CLIENT_H_ */
