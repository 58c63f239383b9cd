/* hapfem C API example: a haptic session that lowers a probe onto the body, renders the
 * force at 1 kHz as a device's servo loop would, and prints what it felt.
 *
 *   hapfem-c-example [host] [port]        (default 127.0.0.1 47600, hapfemd's default scene)
 *
 * Exit status 0 when a force of at least 0.3 N was felt, 1 if none was, 2 if the session
 * could not be opened. Uses only <hapfem/hapfem_client.h>. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <hapfem/hapfem_client.h>

static void sleep_until_ns(int64_t t) {
  for (;;) {
    const int64_t left = t - hapfem_now_ns();
    if (left <= 0) return;
    struct timespec ts = {0, (long)left};
    nanosleep(&ts, NULL);
  }
}

int main(int argc, char** argv) {
  hapfem_config config;
  hapfem_config_default(&config);
  if (argc > 1) config.host = argv[1];
  if (argc > 2) config.port = (uint16_t)atoi(argv[2]);
  config.client_name = "hapfem-c-example";

  hapfem_session* session = NULL;
  if (hapfem_open(&config, 6000, &session) != HAPFEM_OK) {
    fprintf(stderr, "hapfem-c-example: %s\n", hapfem_last_error());
    return 2;
  }
  hapfem_status status;
  hapfem_get_status(session, &status);
  printf("connected: %.0f Hz, surface of %u vertices\n", status.tick_rate_hz, status.vertex_count);

  hapfem_renderer* renderer =
      hapfem_renderer_create(config.max_force_n, config.max_stiffness_n_per_m);
  /* Lower a 2 cm probe above x = 0.2 m from 4 cm over the top face at rest (z = 0.05 m) at
   * 2 cm/s, for at most 4 s, until the rendered force reaches 0.5 N; then hold 0.2 s. */
  const double orientation[4] = {1, 0, 0, 0};
  double position[3] = {0.2, 0.0, 0.11};
  const double velocity[3] = {0.0, 0.0, -0.02};
  double force[3] = {0, 0, 0}, felt = 0.0;
  uint32_t last_model = 0;
  int64_t next = hapfem_now_ns();
  int hold = -1;
  for (int tick = 0; tick < 4000 && hold != 0; ++tick) {
    if (hold < 0) position[2] += velocity[2] * 1e-3;
    if (hapfem_send_pose(session, position, orientation, hold < 0 ? velocity : NULL, NULL) !=
        HAPFEM_OK) {
      fprintf(stderr, "hapfem-c-example: %s\n", hapfem_last_error());
      break;
    }
    hapfem_contact_model model;
    if (hapfem_get_contact_model(session, &model) == HAPFEM_OK && model.sim_tick != last_model) {
      last_model = (uint32_t)model.sim_tick;
      hapfem_renderer_set_model(renderer, &model);
    }
    hapfem_renderer_render(renderer, position, hapfem_now_ns(), force);
    const double magnitude = sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]);
    if (magnitude > felt) felt = magnitude;
    if (hold < 0 && magnitude >= 0.5) hold = 200;
    if (hold > 0) --hold;
    next += 1000000;
    sleep_until_ns(next);
  }
  hapfem_get_status(session, &status);
  printf("probe at z = %.4f m: force (%.3f, %.3f, %.3f) N, largest %.3f N\n", position[2], force[0],
         force[1], force[2], felt);
  printf("round trip %.3f ms, %llu contact models (%llu lost)\n", status.rtt_ms,
         (unsigned long long)status.contact_models, (unsigned long long)status.contact_models_lost);
  hapfem_renderer_destroy(renderer);
  hapfem_close(session);
  return felt >= 0.3 ? 0 : 1;
}
