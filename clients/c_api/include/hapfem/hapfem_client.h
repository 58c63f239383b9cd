/* hapfem client library, C API (docs/CLIENTS.md).
 *
 * One session with hapfemd: connect, send probe poses, read the newest contact model, the
 * surface mesh and vertex frames, send commands, drain a queue of events. The session does its
 * network work on a thread of its own. No function throws or aborts: each returns a status
 * (HAPFEM_OK or a negative HAPFEM_E_* code), and hapfem_last_error() says what went wrong on
 * the calling thread, in English.
 *
 * Conventions
 * - Units are SI: metres, newtons, seconds (N/m, N s/m, N m); times are nanoseconds of the
 *   monotonic clock hapfem_now_ns() reads.
 * - Positions, velocities, forces and torques are in the server's world frame: right-handed,
 *   z up (gravity is -z in the shipped scenes), the frame the scene's mesh is given in.
 *   Quaternions are (w, x, y, z), unit length, rotating body to world. 3x3 matrices are
 *   row-major. Engines with other conventions convert at the boundary with the helpers at the
 *   end of this header (Unity, Unreal).
 *
 * Threads
 * - Every function may be called from any thread, except where it says otherwise.
 * - Calls on one session may run at the same time from several threads (the device's servo
 *   thread sending poses, a render thread reading frames, the game thread draining events):
 *   each takes the session's lock for microseconds, never across a wait, and the network
 *   thread holds it only while it handles one datagram or timer.
 * - hapfem_close frees the session: no other call on that session may run during or after it.
 * - hapfem_next_event is for one thread at a time per session (the queue's single reader).
 * - A renderer is not shared: one thread calls its functions (the servo loop).
 * - Which calls wait: hapfem_open (up to its timeout), hapfem_command (up to its timeout) and
 *   hapfem_close (up to 50 ms, for the Goodbyes). Everything else returns at once, so a game's
 *   main thread uses hapfem_connect, hapfem_send_command and hapfem_next_event instead.
 *
 * Link: `pkg-config --cflags --libs hapfem_client`, or hapfem::c_api from CMake's
 * find_package(hapfem) (docs/CLIENTS.md). Minimal use:
 *
 *   if (hapfem_abi_version() != HAPFEM_ABI_VERSION) return 1;  // header and library differ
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
 * From a game loop, without waiting:
 *
 *   hapfem_session* game = NULL;
 *   hapfem_connect(&config, &game);              // returns at once; the handshake goes on
 *   hapfem_event event;                          // then, every frame:
 *   while (hapfem_next_event(game, &event) == HAPFEM_OK) {
 *     if (event.kind == HAPFEM_EVENT_STATE && event.state == HAPFEM_STATE_CLOSED) break;
 *     if (event.kind == HAPFEM_EVENT_CONTACT_MODEL) (void)event.contact_model.force_n[2];
 *   }
 *   hapfem_close(game);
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

/* HAPFEM_API marks the exported functions: dllexport while building the library on Windows
 * (HAPFEM_BUILDING_C_API), dllimport when using it there; default visibility elsewhere. */
#if defined(_WIN32)
#if defined(HAPFEM_BUILDING_C_API)
#define HAPFEM_API __declspec(dllexport)
#else
#define HAPFEM_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define HAPFEM_API __attribute__((visibility("default")))
#else
#define HAPFEM_API
#endif

/* The ABI this header describes: the layout of its structs and the meaning of its functions.
 * It changes (and with it the library's SONAME, libhapfem_client.so.N) whenever either does;
 * compare it with hapfem_abi_version() before the first other call. */
#define HAPFEM_ABI_VERSION 1

/* Status codes. */
#define HAPFEM_OK 0
#define HAPFEM_E_ARGUMENT (-1)  /* a null pointer, a value out of range, a wrong struct_size */
#define HAPFEM_E_RESOLVE (-2)   /* the host could not be resolved or reached */
#define HAPFEM_E_REJECTED (-3)  /* the server refused the session or command (error text) */
#define HAPFEM_E_NO_ANSWER (-4) /* no answer within the timeout or the attempts */
#define HAPFEM_E_CLOSED (-5)    /* the session ended (timeout, goodbye, lost control) */
#define HAPFEM_E_NONE_YET (-6)  /* nothing of that kind has arrived yet (or the queue is empty) */
#define HAPFEM_E_TOO_SMALL (-7) /* the caller's buffer is too small (sizes are returned) */
#define HAPFEM_E_INTERNAL (-8)  /* an unexpected failure inside the library */

/* Roles (docs/PROTOCOL.md section 5). */
#define HAPFEM_ROLE_HAPTIC 0   /* sends probe poses, receives a contact model every tick */
#define HAPFEM_ROLE_VIEWER 1   /* receives the mesh and vertex frames */
#define HAPFEM_ROLE_OBSERVER 2 /* receives stats and proxy states */
#define HAPFEM_ROLE_LOAD_TEST 3

/* Session states (hapfem_get_state, HAPFEM_EVENT_STATE). */
#define HAPFEM_STATE_CONNECTING 0 /* the handshake is under way */
#define HAPFEM_STATE_CONNECTED 1
#define HAPFEM_STATE_CLOSED 2 /* for good: close the session (hapfem_get_state says why) */

/* Commands. */
#define HAPFEM_COMMAND_RESET 0
#define HAPFEM_COMMAND_PAUSE 1
#define HAPFEM_COMMAND_RESUME 2
#define HAPFEM_COMMAND_START_RECORDING 3 /* argument: a file name in the recording folder */
#define HAPFEM_COMMAND_STOP_RECORDING 4
#define HAPFEM_COMMAND_LOAD_SCENE 5 /* argument: a file name in the scene folder */

/* Tool shapes (hapfem_world.tool_shape). */
#define HAPFEM_TOOL_SPHERE 0 /* the points within tool_radius_m of the pose's position */
#define HAPFEM_TOOL_CAPSULE                                         \
  1 /* within tool_radius_m of a segment of tool_length_m along the \
       tool's local z axis, centred on the pose's position */

/* Contact model flags (bits of hapfem_contact_model.flags). */
#define HAPFEM_FLAG_IN_CONTACT 1u
#define HAPFEM_FLAG_CLAMPED 2u
#define HAPFEM_FLAG_RAMPING_DOWN 4u
#define HAPFEM_FLAG_PAUSED 8u
#define HAPFEM_FLAG_RESET_HAPPENED 16u
#define HAPFEM_FLAG_ARMING 32u
#define HAPFEM_FLAG_GRASPING 64u /* the tool holds the surface: the model may pull and push */

/* Event kinds (hapfem_event.kind), and as bits (1u << kind) of hapfem_config.event_mask. */
#define HAPFEM_EVENT_STATE 0          /* connected, or closed (a session starts connecting) */
#define HAPFEM_EVENT_CONTACT_MODEL 1  /* a contact model arrived: contact_model */
#define HAPFEM_EVENT_FRAME 2          /* a vertex frame completed: frame_id (hapfem_get_frame) */
#define HAPFEM_EVENT_STATS 3          /* server statistics arrived: stats */
#define HAPFEM_EVENT_MESH 4           /* the surface mesh arrived (hapfem_get_mesh) */
#define HAPFEM_EVENT_COMMAND_RESULT 5 /* a command's result: command_id, status */
#define HAPFEM_EVENTS_ALL 0x3fu

typedef struct hapfem_config {
  uint32_t struct_size;    /* sizeof(hapfem_config): set by hapfem_config_default, checked */
  const char* host;        /* default "127.0.0.1" */
  uint16_t port;           /* default 47600 */
  int role;                /* HAPFEM_ROLE_*, default haptic */
  const char* client_name; /* default "hapfem-c" (at most 64 bytes are sent) */
  /* The device's limits (haptic sessions; the server clamps force and stiffness to them). */
  double max_force_n, max_stiffness_n_per_m, max_damping_n_s_per_m;
  /* Requested stream rates, Hz (0: not wanted). Haptic sessions always get contact models. */
  double proxy_states_hz, vertex_frames_hz, stats_hz;
  int fetch_mesh;      /* nonzero: download the surface mesh after connecting */
  uint32_t event_mask; /* which events to queue (bits 1u << HAPFEM_EVENT_*); default all */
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
  uint32_t pose_sequence;      /* the pose it answers (hapfem_send_pose's sequence) */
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
  uint64_t events_dropped;      /* events the queue had no room for (drain it more often) */
} hapfem_status;

/* What the server simulates around the probe, from its welcome (docs/PROTOCOL.md section 3):
 * the tool a pose is the pose of, and the world's gravity and up direction. */
typedef struct hapfem_world {
  int tool_shape; /* HAPFEM_TOOL_* */
  double tool_radius_m;
  double tool_length_m;       /* capsule only; 0 for a sphere */
  double gravity_m_per_s2[3]; /* world frame; zero: the scene has none */
  double up[3];               /* unit, world frame: against gravity (+z without it) */
} hapfem_world;

/* The server's statistics (the Stats stream, stats_hz). */
typedef struct hapfem_stats {
  uint64_t sim_tick;
  double step_ms_median, step_ms_p99, step_ms_max; /* the simulation step, ms (server) */
  uint64_t ticks_run, ticks_missed, resets;
  uint32_t sessions;
  uint64_t datagrams_received, datagrams_sent, datagrams_dropped;
} hapfem_stats;

/* One queued event: kind says which of the fields below it fills. */
typedef struct hapfem_event {
  int kind;            /* HAPFEM_EVENT_* */
  int state;           /* STATE: the new HAPFEM_STATE_* */
  int status;          /* STATE (closed: why, a HAPFEM_E_*), COMMAND_RESULT: HAPFEM_OK or not */
  uint32_t frame_id;   /* FRAME */
  uint32_t command_id; /* COMMAND_RESULT: what hapfem_send_command returned */
  int64_t time_ns;     /* hapfem_now_ns() when the library queued it */
  uint64_t sim_tick;   /* FRAME, STATS, CONTACT_MODEL: the server tick */
  hapfem_contact_model contact_model; /* CONTACT_MODEL */
  hapfem_stats stats;                 /* STATS */
} hapfem_event;

/* The ABI of the loaded library (HAPFEM_ABI_VERSION of the header it was built with). */
HAPFEM_API uint32_t hapfem_abi_version(void);

/* Fills *config with the defaults above (struct_size included). */
HAPFEM_API void hapfem_config_default(hapfem_config* config);

/* Connects (handshake), waiting up to timeout_ms. On success *session is a new session to
 * close with hapfem_close; on failure *session is NULL. Waits: not for a game's main thread. */
HAPFEM_API int hapfem_open(const hapfem_config* config, int timeout_ms, hapfem_session** session);

/* Starts connecting and returns at once: *session is a new session in HAPFEM_STATE_CONNECTING
 * (close it with hapfem_close, whatever happens next). Follow it with hapfem_get_state or the
 * HAPFEM_EVENT_STATE events. HAPFEM_E_RESOLVE if the host cannot be resolved (which may take
 * as long as the system's resolver does: give an address to never wait). */
HAPFEM_API int hapfem_connect(const hapfem_config* config, hapfem_session** session);

/* The session's state into *state (HAPFEM_STATE_*). Returns HAPFEM_OK while connecting or
 * connected; once closed, the reason: HAPFEM_E_REJECTED, HAPFEM_E_NO_ANSWER or
 * HAPFEM_E_CLOSED, with the error text. */
HAPFEM_API int hapfem_get_state(hapfem_session* session, int* state);

/* Says goodbye and frees the session (waits up to 50 ms). NULL is allowed. Races nothing:
 * no other call on this session may run during or after it. */
HAPFEM_API void hapfem_close(hapfem_session* session);

/* Grasping (docs/HAPTICS.md): nonzero, the poses sent from now on ask to hold the surface
 * under the tool (a device's grasp button held); zero, to let go. HAPFEM_FLAG_GRASPING in the
 * contact models says it holds. */
HAPFEM_API int hapfem_set_grasp(hapfem_session* session, int grasp);

/* Sends the probe's pose (haptic sessions): position_m[3], orientation[4] (w, x, y, z; NULL:
 * identity), velocity_m_per_s[3] (NULL: zero). *sequence (if not NULL) gets the pose's
 * sequence, which the contact models computed at it echo. Sends from the calling thread. */
HAPFEM_API int hapfem_send_pose(hapfem_session* session, const double position_m[3],
                                const double orientation[4], const double velocity_m_per_s[3],
                                uint32_t* sequence);

/* The newest contact model; HAPFEM_E_NONE_YET before the first. */
HAPFEM_API int hapfem_get_contact_model(hapfem_session* session, hapfem_contact_model* model);

HAPFEM_API int hapfem_get_status(hapfem_session* session, hapfem_status* status);

/* The tool and the world of the session's welcome; HAPFEM_E_NONE_YET before it, or from an
 * older server whose welcome does not say. */
HAPFEM_API int hapfem_get_world(hapfem_session* session, hapfem_world* world);

/* The newest server statistics (stats_hz > 0); HAPFEM_E_NONE_YET before the first. */
HAPFEM_API int hapfem_get_stats(hapfem_session* session, hapfem_stats* stats);

/* The surface mesh (fetch_mesh): rest positions (3 floats per vertex) and triangles (3
 * indices each, counter-clockwise seen from outside). *vertex_count and *triangle_count are
 * set to the mesh's sizes; if the buffers hold fewer, HAPFEM_E_TOO_SMALL and nothing else is
 * written (call with NULL buffers and 0 capacities to ask the sizes). */
HAPFEM_API int hapfem_get_mesh(hapfem_session* session, float* positions_m, size_t max_vertices,
                               uint32_t* triangles, size_t max_triangles, size_t* vertex_count,
                               size_t* triangle_count);

/* The newest complete vertex frame: every surface vertex's position (3 floats each) and its
 * frame id. HAPFEM_E_NONE_YET before the first, HAPFEM_E_TOO_SMALL as for the mesh. Copies
 * into the caller's buffer and allocates nothing. */
HAPFEM_API int hapfem_get_frame(hapfem_session* session, float* positions_m, size_t max_vertices,
                                uint32_t* frame_id);

/* The visual surface (a scene with [visual], docs/PROTOCOL.md section 6), once the mesh has
 * come: its triangles (3 visual-vertex indices each) and, when *has_tex_coords is set, its
 * texture coordinates (2 floats per vertex; tex_coords may be NULL without them). Sizes as
 * hapfem_get_mesh; HAPFEM_E_NONE_YET before the mesh or when the scene has no visual surface. */
HAPFEM_API int hapfem_get_visual_mesh(hapfem_session* session, uint32_t* triangles,
                                      size_t max_triangles, float* tex_coords, size_t max_vertices,
                                      size_t* vertex_count, size_t* triangle_count,
                                      int* has_tex_coords);

/* The visual surface at the newest complete vertex frame: every visual vertex's position and
 * unit normal (3 floats each) and the frame's id, rebuilt from the frame (the binding applied,
 * the normals turned with the surface). HAPFEM_E_NONE_YET before the mesh and a frame, and
 * once after a scene reload; HAPFEM_E_TOO_SMALL when max_vertices is below the vertex count.
 * One thread at a time per session; allocates only at the first call after a mesh came. */
HAPFEM_API int hapfem_get_visual_frame(hapfem_session* session, float* positions_m, float* normals,
                                       size_t max_vertices, uint32_t* frame_id);

/* The oldest queued event into *event, removed from the queue; HAPFEM_E_NONE_YET when the
 * queue is empty. Never waits. One thread at a time per session. The queue holds 1,024
 * events; past that new ones are dropped and counted (hapfem_status.events_dropped). */
HAPFEM_API int hapfem_next_event(hapfem_session* session, hapfem_event* event);

/* Sends a command (HAPFEM_COMMAND_*; argument may be NULL) and returns at once; its result
 * comes as a HAPFEM_EVENT_COMMAND_RESULT with this *command_id. */
HAPFEM_API int hapfem_send_command(hapfem_session* session, int kind, const char* argument,
                                   uint32_t* command_id);

/* Sends a command and waits up to timeout_ms for its result. HAPFEM_OK if the server carried
 * it out; HAPFEM_E_REJECTED if it refused (the error text says why); HAPFEM_E_NO_ANSWER if no
 * result came in time. Waits: not for a game's main thread (hapfem_send_command is). */
HAPFEM_API int hapfem_command(hapfem_session* session, int kind, const char* argument,
                              int timeout_ms);

/* The library's clock, ns (the one received_ns, expires_ns and time_ns are in). */
HAPFEM_API int64_t hapfem_now_ns(void);

/* What the last failing call on this thread said ("" if none). */
HAPFEM_API const char* hapfem_last_error(void);

/* The library's version and the protocol it speaks: "0.1.0 (protocol 1)". */
HAPFEM_API const char* hapfem_version(void);

/* The device-side renderer (docs/HAPTICS.md): F = F0 + K (x - x0) within the validity radius,
 * never pulling into the surface, cross-faded between models and ramped to zero on expiry,
 * clamped to the device's limits, kept passive across the network's delay by a time-domain
 * passivity controller (on by default, its damper within 2 N s/m until set). For the device's
 * servo loop; allocation-free per tick. */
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
/* The passivity controller: enabled (1) or not (0), and the device's damping limit, N s/m (> 0,
 * the ceiling of its damper). Call before the first hapfem_renderer_render: the renderer
 * starts over. */
HAPFEM_API int hapfem_renderer_set_passivity(hapfem_renderer* renderer, int enabled,
                                             double max_damping_n_s_per_m);
/* What the passivity controller's damper has taken out so far, J (0 for a null renderer). */
HAPFEM_API double hapfem_renderer_dissipated_energy_j(const hapfem_renderer* renderer);

/* Engine conventions. The server's frame is right-handed and z up, in metres, with (w, x, y, z)
 * quaternions; these convert at the boundary. Each is an exact axis relabelling (and a unit
 * scale for Unreal): converting there and back returns the input, and rotating a vector then
 * converting equals converting both then rotating. A function may write in place (in == out).
 *
 * Unity: left-handed, y up, metres, Quaternion (x, y, z, w). hapfem (x, y, z) = Unity (x, z, y);
 * the same for positions, velocities and forces. */
HAPFEM_API void hapfem_vector_from_unity(const double unity[3], double hapfem[3]);
HAPFEM_API void hapfem_vector_to_unity(const double hapfem[3], double unity[3]);
HAPFEM_API void hapfem_rotation_from_unity(const double unity_xyzw[4], double hapfem_wxyz[4]);
HAPFEM_API void hapfem_rotation_to_unity(const double hapfem_wxyz[4], double unity_xyzw[4]);
/* Unreal: left-handed, z up (x forward, y right), centimetres, FQuat (x, y, z, w).
 * hapfem (x, y, z) = Unreal (x, -y, z): positions also scaled (cm <-> m), directions (forces in
 * N, unit vectors) not. */
HAPFEM_API void hapfem_position_from_unreal(const double unreal_cm[3], double hapfem_m[3]);
HAPFEM_API void hapfem_position_to_unreal(const double hapfem_m[3], double unreal_cm[3]);
HAPFEM_API void hapfem_direction_from_unreal(const double unreal[3], double hapfem[3]);
HAPFEM_API void hapfem_direction_to_unreal(const double hapfem[3], double unreal[3]);
HAPFEM_API void hapfem_rotation_from_unreal(const double unreal_xyzw[4], double hapfem_wxyz[4]);
HAPFEM_API void hapfem_rotation_to_unreal(const double hapfem_wxyz[4], double unreal_xyzw[4]);

#ifdef __cplusplus
}
#endif

#endif /* HAPFEM_CLIENT_H_ */
