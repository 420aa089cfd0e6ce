#!/usr/bin/env python3
"""A response figure of the memo (figs. 18, 19) from Python: case 19-03 (elevator 3211, 35 m/s)
flown with the conventional IMU and the FOG-IMU (fog_analog), the true pitch rate q and what each
IMU measured of it, the stretch with the SAS OFF shaded. wtsim.simulate flies the runs in-process
at global seed 1, so the curves are those of `wtsim run --cases 19-03` at its default seed (and of
`wtsim report`'s response_19-03.png).

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/memo_figure.py q_19-03.png [CONFIG]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import wtsim

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
png = sys.argv[1]
config = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "config", "table4.yaml")

fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
for ax, imu in zip(axes, ["conventional", "fog_analog"]):
    h = wtsim.simulate(config, "19-03", imu)
    ax.fill_between(h.t_s, 0, 1, where=h.sas_on == 0, transform=ax.get_xaxis_transform(), color="0.88", label="SAS OFF")
    ax.plot(h.t_s, h.q_deg_s, lw=2, alpha=0.6, label="q true")
    ax.plot(h.t_s, h.q_meas_deg_s, lw=0.8, label=f"q measured ({imu})")
    ax.set_ylabel("q [deg/s]")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
axes[0].set_title("Case 19-03: elevator 3211, 3 deg, 35 m/s; the SAS is OFF while the input is flown", fontsize=10)
axes[1].set_xlabel("time [s]")
axes[1].set_xlim(0, 8)
fig.savefig(png, dpi=100, bbox_inches="tight", metadata={"Software": None})
print(png)
