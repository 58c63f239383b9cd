/* hapfem device plugins: the C ABI of a haptic device backend (docs/CLIENTS.md "Device
 * plugins"). A backend is a shared library, libhapfem-device-<name>.so, that exports
 *
 *   const hapfem_device_plugin* hapfem_device_plugin_entry(void);
 *
 * hapfem-device --device <name> loads it with dlopen and drives the device through it: open,
 * then once per servo tick read the state and write the force, then close. Everything a
 * backend reports is in the device's own frame and SI units (m, m/s, N, N m, N/m, N s/m); the
 * workspace mapping to the scene's frame is hapfem-device's.
 *
 * Threads: every function is called from one thread, the servo loop's, except open and close
 * (the main thread, before and after the loop). read and write are called at the servo rate
 * (1 kHz by default) and must not block longer than a servo period; a backend whose SDK runs a
 * servo thread of its own exchanges the newest state and force with it. Each function returns
 * HAPFEM_DEVICE_OK or a negative HAPFEM_DEVICE_E_*; last_error says what went wrong. */
#ifndef HAPFEM_DEVICE_PLUGIN_H_
#define HAPFEM_DEVICE_PLUGIN_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HAPFEM_DEVICE_PLUGIN_ABI 1

#define HAPFEM_DEVICE_OK 0
#define HAPFEM_DEVICE_E_UNAVAILABLE (-1) /* no such device, or its SDK library is missing */
#define HAPFEM_DEVICE_E_LOST (-2)        /* the device went away (unplugged, an SDK error) */
#define HAPFEM_DEVICE_E_ARGUMENT (-3)

typedef struct hapfem_device hapfem_device; /* the backend's, opaque */

/* What the device can render and where it reaches. */
typedef struct hapfem_device_limits {
  double max_force_n, max_stiffness_n_per_m, max_damping_n_s_per_m;
  double workspace_min_m[3], workspace_max_m[3]; /* the device frame's box it reaches */
  char name[64];                                 /* e.g. "omega.3 (DHD)", NUL-terminated */
} hapfem_device_limits;

/* The end effector this tick, device frame. */
typedef struct hapfem_device_state {
  double position_m[3];
  double velocity_m_per_s[3];
  double orientation[4]; /* w, x, y, z: the end effector's frame in the device's */
  uint32_t buttons;      /* bit i: button i held */
} hapfem_device_state;

typedef struct hapfem_device_plugin {
  uint32_t abi_version; /* HAPFEM_DEVICE_PLUGIN_ABI */
  uint32_t struct_size; /* sizeof(hapfem_device_plugin) */
  const char* name;     /* the name --device takes, e.g. "dhd" */
  /* Opens the device. options: the text after "name:" in --device (may be ""). On failure
   * NULL, with the reason in error (at most error_size bytes, NUL-terminated). */
  hapfem_device* (*open)(const char* options, char* error, size_t error_size);
  void (*close)(hapfem_device* device); /* forces off first; NULL allowed */
  int (*limits)(hapfem_device* device, hapfem_device_limits* limits);
  int (*read)(hapfem_device* device, hapfem_device_state* state);
  /* The force and torque to render until the next write, device frame. */
  int (*write)(hapfem_device* device, const double force_n[3], const double torque_n_m[3]);
  const char* (*last_error)(hapfem_device* device);
  /* Simulated devices only (NULL on real ones): move the simulated hand that holds the device
   * towards target_m, device frame; the work the written forces did on the device so far, J. */
  int (*simulate_hand)(hapfem_device* device, const double target_m[3]);
  double (*work_j)(hapfem_device* device);
} hapfem_device_plugin;

/* The entry point every backend exports (default visibility). */
typedef const hapfem_device_plugin* (*hapfem_device_plugin_entry_fn)(void);
#define HAPFEM_DEVICE_PLUGIN_ENTRY "hapfem_device_plugin_entry"

/* Defines the entry point of a backend whose table is `plugin` (a hapfem_device_plugin). */
#ifdef __cplusplus
#define HAPFEM_DEVICE_PLUGIN_EXPORT(plugin)                                     \
  extern "C" __attribute__((visibility("default"))) const hapfem_device_plugin* \
  hapfem_device_plugin_entry(void) {                                            \
    return &(plugin);                                                           \
  }
#else
#define HAPFEM_DEVICE_PLUGIN_EXPORT(plugin)                                                      \
  __attribute__((visibility("default"))) const hapfem_device_plugin* hapfem_device_plugin_entry( \
      void) {                                                                                    \
    return &(plugin);                                                                            \
  }
#endif

#ifdef __cplusplus
}
#endif

#endif /* HAPFEM_DEVICE_PLUGIN_H_ */
