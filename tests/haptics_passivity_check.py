#!/usr/bin/python3
"""Checks hapfem-haptics --quick's passivity cells (docs/HAPTICS.md, "Passivity across delay").

Each simulated device at its stiffness limit, one-way delays of 0, 1, 5 and 20 ms: with the
passivity controller every run is stable (net work on the device at most 1 uJ, the hold's swing
under 0.5 mm) and holds within 10 % of the 0 ms run's force, but the omega.x at 20 ms, whose
transparency price is larger (measured and written down there). Usage: haptics_passivity_check.py
JSON
"""
import json
import sys

cells = [c for c in json.load(open(sys.argv[1]))["passivity"] if c["renderer"] == "model+passivity"]
failures = []
reference = {c["device"]: c["hold_force_n"] for c in cells if c["delay_ms"] == 0}
for c in cells:
    name = f'{c["device"]} at {c["delay_ms"]} ms, {c["coupling_n_per_m"]:g} N/m'
    if not c["stable"]:
        failures.append(f'{name}: not stable (work {c["energy_j"]:.3g} J, swing {c["hold_swing_m"]:.3g} m)')
    exempt = c["device"] == "omega" and c["delay_ms"] == 20
    if not exempt and c["hold_force_n"] < 0.9 * reference[c["device"]]:
        failures.append(f'{name}: holds {c["hold_force_n"]:.3f} N, under 90 % of '
                        f'{reference[c["device"]]:.3f} N at 0 ms')
if len(cells) != 8:
    failures.append(f"expected 8 model+passivity cells, found {len(cells)}")
for f in failures:
    print("haptics_passivity_check:", f)
sys.exit(1 if failures else 0)
