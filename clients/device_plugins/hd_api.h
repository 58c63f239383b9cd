#pragma once
// The parts of 3D Systems' OpenHaptics HD API (hdDefines.h, hdScheduler.h of OpenHaptics 3)
// that the openhaptics plugin uses: types, enum values and their units. The SDK is loaded at
// run time, so its headers are not needed to build; tests/devices/fake_hd.cc uses these too.

namespace hapfem::hd_api {

using HHD = unsigned int;
using HDenum = unsigned int;
using HDerror = unsigned int;
using HDCallbackCode = unsigned int;
using HDSchedulerHandle = unsigned long;
struct HDErrorInfo {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
};
using HDSchedulerCallback = HDCallbackCode (*)(void*);

inline constexpr HHD HD_INVALID_HANDLE = 0xFFFFFFFF;
inline constexpr HDerror HD_SUCCESS = 0x0000, HD_DEVICE_FAULT = 0x0300, HD_COMM_ERROR = 0x0302,
                         HD_ILLEGAL_BEGIN = 0x0400;
// hdGetDoublev / hdGetIntegerv / hdSetDoublev; units as the SDK has them.
inline constexpr HDenum HD_CURRENT_BUTTONS = 0x2000;           // int, a bit per button
inline constexpr HDenum HD_CURRENT_POSITION = 0x2050;          // mm, 3 doubles
inline constexpr HDenum HD_CURRENT_VELOCITY = 0x2051;          // mm/s, 3 doubles
inline constexpr HDenum HD_CURRENT_TRANSFORM = 0x2052;         // 4x4, column-major, mm
inline constexpr HDenum HD_MAX_WORKSPACE_DIMENSIONS = 0x2550;  // mm: min x, y, z, max x, y, z
inline constexpr HDenum HD_NOMINAL_MAX_STIFFNESS = 0x2602;     // N/mm
inline constexpr HDenum HD_NOMINAL_MAX_FORCE = 0x2603;         // N
inline constexpr HDenum HD_NOMINAL_MAX_DAMPING = 0x2609;       // N s/mm
inline constexpr HDenum HD_CURRENT_FORCE = 0x2700;             // N, 3 doubles
inline constexpr HDenum HD_FORCE_OUTPUT = 0x4000;              // hdEnable
inline constexpr HDCallbackCode HD_CALLBACK_DONE = 0, HD_CALLBACK_CONTINUE = 1;
inline constexpr unsigned short HD_MAX_SCHEDULER_PRIORITY = 0xFFFF;

}  // namespace hapfem::hd_api
