"""A small workspace study: sample configurations, bin where the tip lands in voxels, and read
the reachable volume and the manipulability off the result.

    python python/examples/workspace.py          # the fast CPU path
    python python/examples/workspace.py --gpu    # the GPU's fused kernel, where an adapter opens
"""

import sys

import screwbatch as sb

arm = sb.Robot("ur5e")
# backend=None lets the library choose: the GPU where an adapter opens, else the fast CPU path
# with a warning that says why. "cpu" is the fast path; precision="f64" would be the reference.
backend = None if "--gpu" in sys.argv[1:] else "cpu"
# 20,000 uniform samples in 10 cm voxels, without the boundary refinement that the default adds
# (refine=True: more samples, a volume nearer the converged one). `screwbatch workspace --robot
# ur5e --samples 20000 --voxel 0.1 --no-refine --backend cpu` is the same study.
ws = sb.workspace(arm, samples=20_000, voxel=0.1, backend=backend, refine=False)

s = ws["summary"]  # what the command line's summary.json holds
print(f"{s['samples']} samples of the {arm.name} on {s['backend']} ({s['adapter']})")
print(f"reachable volume: {s['reachable_volume_m3']:.3f} m³ in {s['occupied_voxels']} voxels of {ws['voxel']} m")
print(f"reach from the base: {s['reach_min_m']:.3f} to {s['reach_max_m']:.3f} m")
m = s["manipulability"]
print(f"manipulability: median {m['p50']:.4f}, 95th percentile {m['p95']:.4f}")
ns = s["near_singular"]
print(f"near-singular (sigma_min < {ns['sigma_min_below']}): {100 * ns['fraction']:.2f}% of samples")
# One row per occupied voxel (columns ws["voxel_columns"]), and the maps on the grid, [ix, iy, iz].
print(f"voxel table: {ws['voxels'].shape[0]} rows of {ws['voxel_columns']}")
print(f"count map {ws['counts'].shape}, {int(ws['counts'].sum())} samples inside the grid")
