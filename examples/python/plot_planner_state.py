"""The planner's view at one replan of a shipped scenario, in four panels.

Flies SPOT through the `corner` scenario in the simulator (spot.sim.run_trial)
and asks for a snapshot of the planner at the first replan after t = 4 s:
the potential-obstacle belief M_p, the urgency U_p, the sector urgency per
azimuth bin with the chosen camera yaw θ*, and the planned trajectory.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/plot_planner_state.py [out.png]
"""
import math
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle, Wedge  # noqa: E402

import spot  # noqa: E402
import spot.sim  # noqa: E402

SCENARIO, METHOD, SEED, TIME = "corner", "spot", 1, 4.0
out_png = sys.argv[1] if len(sys.argv) > 1 else "planner_state.png"

# 1. One trial with a snapshot of the planner's layers at the first replan after TIME.
scenario = spot.sim.load_scenario(SCENARIO)
trial = spot.sim.run_trial(scenario, METHOD, SEED, snapshots=[TIME])
snap = trial["snapshots"][0]
print("%s/%s seed %d: %s; snapshot at t = %.2f s, status %s" % (
    SCENARIO, METHOD, SEED, trial["outcome"], snap["time"], snap["status"]))


def extent(layer):
    """imshow extent of a layer: array[j, i] is cell (i, j), origin at the lower-left corner."""
    ny, nx = layer["array"].shape
    ox, oy = layer["origin"]
    r = layer["resolution"]
    return [ox, ox + nx * r, oy, oy + ny * r]


# 2. The trajectory from the snapshot's spline, the flown path from the log.
traj = snap["trajectory"]
planned = traj.position(np.linspace(0.0, traj.duration(), 100)) if traj is not None else np.zeros((0, 3))
flown = trial["log"]["position"]
uav = snap["position"]
fov = spot.FovParams()


def decorate(ax, title):
    for b in scenario.boxes:
        ax.add_patch(Rectangle((b[0], b[1]), b[3] - b[0], b[4] - b[1], color="0.35"))
    ax.plot(flown[:, 0], flown[:, 1], color="0.6", lw=1, label="flown (whole trial)")
    ax.plot(planned[:, 0], planned[:, 1], color="tab:red", lw=2, label="planned trajectory")
    if len(snap["guide_path"]):
        ax.plot(snap["guide_path"][:, 0], snap["guide_path"][:, 1], "--", color="tab:orange", lw=1, label="guide path")
    ax.plot(*uav[:2], "o", color="tab:red")
    yaw = math.degrees(snap["camera_yaw"])
    ax.add_patch(Wedge(uav[:2], fov.range_max, yaw - fov.hfov_deg / 2, yaw + fov.hfov_deg / 2,
                       fill=False, ec="tab:cyan", lw=1.5, label="camera FoV"))
    for p in snap["pedestrians"]:
        ax.plot(*p, "s", color="tab:purple", ms=6)
    for t in snap["tracks"]:
        ax.plot(t[0], t[1], "x", color="white", ms=8)
    ax.set_xlim(scenario.bounds[0], scenario.bounds[2])
    ax.set_ylim(scenario.bounds[1], scenario.bounds[3])
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


fig = plt.figure(figsize=(14, 11))

# 3. Belief M_p (never-seen space that may hide a pedestrian).
ax = fig.add_subplot(2, 2, 1)
mp = snap["layers"]["potential_belief"]
im = ax.imshow(mp["array"], origin="lower", extent=extent(mp), cmap="viridis", vmin=0, vmax=spot.BeliefParams().prior)
fig.colorbar(im, ax=ax, shrink=0.8, label="M_p")
decorate(ax, "potential-obstacle belief M_p (t = %.2f s)" % snap["time"])
ax.legend(loc="lower right", fontsize=7)

# 4. Urgency U_p along the planned trajectory.
ax = fig.add_subplot(2, 2, 2)
up = snap["layers"]["potential_urgency"]
im = ax.imshow(up["array"], origin="lower", extent=extent(up), cmap="magma")
fig.colorbar(im, ax=ax, shrink=0.8, label="U_p")
decorate(ax, "potential urgency U_p")

# 5. Sector urgency per azimuth bin B_k, visible radius ρ_k and θ*.
sector = snap["sector"]
bins = sector["bins"]
k = np.arange(len(bins))
theta = (k + 0.5) * sector["bin_width"]
ax = fig.add_subplot(2, 2, 3, projection="polar")
ax.bar(theta, bins / max(bins.max(), 1e-12), width=sector["bin_width"], color="tab:orange", alpha=0.8,
       label="B_k (normalised)")
if len(sector["visible_radius"]):
    ax.plot(theta, sector["visible_radius"] / fov.range_max, color="tab:blue", lw=1, label="ρ_k / r_s")
ax.plot([snap["camera_yaw_target"]] * 2, [0, 1.1], color="tab:red", lw=2, label="θ* (target)")
ax.plot([snap["camera_yaw"]] * 2, [0, 1.1], color="tab:cyan", lw=1.5, label="camera yaw")
ax.set_title("sector urgency per azimuth bin")
ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.15, -0.15))

# 6. The window sums S_m over the yaw of each window's centre.
ax = fig.add_subplot(2, 2, 4)
w = sector["window_bins"]
centre = np.degrees(np.angle(np.exp(1j * (k + w / 2) * sector["bin_width"])))
order = np.argsort(centre)
ax.plot(centre[order], sector["curve"][order], color="tab:orange")
ax.axvline(math.degrees(snap["camera_yaw_target"]), color="tab:red", label="θ*")
ax.axvline(math.degrees(math.atan2(math.sin(snap["camera_yaw"]), math.cos(snap["camera_yaw"]))), color="tab:cyan",
           label="camera yaw")
ax.set_xlabel("window centre azimuth (deg)")
ax.set_ylabel("S_m (sector urgency)")
ax.set_title("sector urgency of each camera window (value %.3g at θ*)" % snap["sector_value"])
ax.legend()

fig.suptitle("SPOT planner state: %s, %s, seed %d" % (SCENARIO, METHOD, SEED))
fig.tight_layout()
fig.savefig(out_png, dpi=90)
print("wrote", out_png)
