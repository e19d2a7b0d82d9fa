#!/usr/bin/env python3
"""Lavapipe's kernels over the fast path's, per run: the goal is at least half, from 1e4 up.

Runs `screwbatch bench --backends cpu,gpu` RUNS times per Mesa, alternating the system's Mesa
and each `--mesa DIR` unpacked by `.ci/mesa-backports DIR` (its `env` sourced for that run), so
that the machine's minute-to-minute speed falls on both alike. Each run's lavapipe kernel-only
figure is divided by the same run's fast path kernel-only figure (measured seconds apart); the
table gives, per Mesa, kernel and batch, the median and the range of those ratios, by the
timestamps and by submit-and-wait. Only ratios are printed: absolute figures move up to 2x
between minutes on a shared 2-core machine.

    python3 benches/lavapipe/ratios.py --bin target/release/screwbatch \\
        --mesa target/mesa-backports --runs 6 [--json ratios.json]

Two builds (or one build under two environments) against each other: name each with `--variant
NAME=BINARY[,VAR=VALUE...]`, repeated. Every round then runs each variant under each Mesa in
turn, and the table gives each variant's median and range, then the best of its runs' lavapipe
figures and that over the best of its fast-path figures (a single run on a shared machine
misleads by up to 1.5x; the best of five or more has held up), and then lavapipe's host share
(end to end less the resident submit-and-wait: what a change on the host's side moves).

    python3 benches/lavapipe/ratios.py --variant before=/tmp/before/screwbatch \\
        --variant after=target/release/screwbatch --mesa target/mesa-backports --runs 5

The system's Mesa needs `apt-get install -y mesa-vulkan-drivers`; no GPU is used.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def mesa_env(directory):
    """The environment that `source DIR/env` gives: its exported variables, expanded."""
    script = f'set -e; source "{directory}/env"; env -0'
    out = subprocess.run(["bash", "-c", script], check=True, capture_output=True).stdout
    return dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)


def driver(binary, env):
    """The Vulkan adapter's line of `screwbatch info --adapters` (it names the Mesa)."""
    done = subprocess.run([binary, "info", "--adapters"], env=env, capture_output=True, text=True)
    lines = [line for line in done.stdout.splitlines() if "(Vulkan, Cpu;" in line]
    if not lines:
        sys.exit(f"no Vulkan CPU adapter (lavapipe) under this environment:\n{done.stdout}{done.stderr}")
    return lines[0].split(" f64:")[0]


def one_run(binary, env, kernels, sizes, seconds):
    """The bench's records of one run."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.json")
        command = [binary, "bench", "--kernels", kernels, "--backends", "cpu,gpu",
                   "--sizes", sizes, "--seconds", str(seconds), "--json", path]
        done = subprocess.run(command, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"{' '.join(command)} failed:\n{done.stderr}")
        with open(path) as f:
            return json.load(f)


def ratios(records):
    """Per (kernel, batch): lavapipe's kernel-only figures over the fast path's, by timestamps and
    by submit-and-wait, then lavapipe's and the fast path's own figures."""
    ours = {(r["kernel"], r["batch"], r["backend"]): r for r in records}
    out = {}
    for (kernel, batch, backend), gpu in ours.items():
        cpu = ours.get((kernel, batch, "cpu"))
        if backend != "gpu" or cpu is None or not cpu.get("kernel_throughput_per_s"):
            continue
        fast = cpu["kernel_throughput_per_s"]
        stamps = gpu.get("kernel_throughput_per_s")
        wait = gpu.get("submit_wait_throughput_per_s")
        out[(kernel, batch)] = (stamps and stamps / fast, wait and wait / fast, stamps, fast)
    return out


def machine():
    """The CPU's model name and whether it has AVX-512 (the fast path's width)."""
    try:
        with open("/proc/cpuinfo") as f:
            info = f.read()
    except OSError:
        return "unknown"
    model = next((l.split(":", 1)[1].strip() for l in info.splitlines() if l.startswith("model name")), "?")
    return f"{model}, {os.cpu_count()} cores, {'AVX-512' if 'avx512f' in info else 'no AVX-512'}"


def spread(values):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    return f"{100 * statistics.median(values):.0f}% ({100 * min(values):.0f}-{100 * max(values):.0f})"


def variant(spec):
    """NAME=BINARY[,VAR=VALUE...] → (name, binary, environment additions)."""
    name, _, rest = spec.partition("=")
    binary, *assignments = rest.split(",")
    if not name or not binary or any("=" not in x for x in assignments):
        raise argparse.ArgumentTypeError(f"{spec!r}: expected NAME=BINARY[,VAR=VALUE...]")
    return name, binary, dict(x.split("=", 1) for x in assignments)


def best(runs, key):
    """The best lavapipe figure of the runs, and it over the best fast-path figure."""
    stamps = [r[key][2] for r in runs if key in r and r[key][2]]
    fast = [r[key][3] for r in runs if key in r and r[key][3]]
    if not stamps or not fast:
        return "-"
    return f"{max(stamps):.3g} ({100 * max(stamps) / max(fast):.0f}%)"


def host_shares(mesas, variants, records, order):
    """Per variant: lavapipe's end to end less its resident submit-and-wait, the host's share (the
    conversions, the upload's and the read-back's copies), which a change to the host's side
    moves and the kernel-only ratios do not show."""
    print("\nlavapipe's host share (end to end less submit-and-wait), ms, median (range)")
    for m, _ in mesas:
        shares = {}
        for v, _, _ in variants:
            for recs in records[(m, v)]:
                for r in recs:
                    if r["backend"] == "gpu" and r.get("submit_wait_median_s"):
                        key = (r["kernel"], r["batch"])
                        ms = 1e3 * (r["median_s"] - r["submit_wait_median_s"])
                        shares.setdefault(key, {}).setdefault(v, []).append(ms)
        print(f"{m}:")
        for key in sorted(shares, key=order):
            line = f"{key[0]:<10}{key[1]:>9}  "
            for v, _, _ in variants:
                xs = shares[key].get(v, [])
                cell = f"{statistics.median(xs):.3g} ({min(xs):.3g}-{max(xs):.3g})" if xs else "-"
                line += f"{v + ' ' + cell:<34}"
            print(line)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default="target/release/screwbatch")
    p.add_argument("--variant", action="append", type=variant, default=[],
                   help="NAME=BINARY[,VAR=VALUE...] (repeatable; replaces --bin)")
    p.add_argument("--mesa", action="append", default=[], help="a DIR of .ci/mesa-backports (repeatable)")
    p.add_argument("--no-system", action="store_true", help="only the --mesa DIRs, not the system's Mesa")
    p.add_argument("--runs", type=int, default=6, help="runs per Mesa (and variant)")
    p.add_argument("--kernels", default="fk,jacobian,rnea,crba,aba")
    p.add_argument("--sizes", default="10000,100000,1000000")
    p.add_argument("--seconds", type=float, default=0.3)
    p.add_argument("--json", help="write every run's ratios and the bench's records here")
    a = p.parse_args()

    system = dict(os.environ)
    for key in ("VK_ICD_FILENAMES", "LD_LIBRARY_PATH"):
        system.pop(key, None)
    # Vulkan alone: the GL backend's llvmpipe is another adapter of the same name.
    system["WGPU_BACKEND"] = "vulkan"
    mesas = ([] if a.no_system else [("system", system)]) + [(d, {**system, **mesa_env(d)}) for d in a.mesa]
    if not mesas:
        sys.exit("--no-system needs a --mesa DIR")
    variants = a.variant or [("build", a.bin, {})]
    runs = {(m, v): [] for m, _ in mesas for v, _, _ in variants}
    records = {(m, v): [] for m, _ in mesas for v, _, _ in variants}
    adapters = {name: driver(variants[0][1], env) for name, env in mesas}
    for i in range(a.runs):
        for v, binary, extra in variants:
            for m, env in mesas:
                recs = one_run(binary, {**env, **extra}, a.kernels, a.sizes, a.seconds)
                records[(m, v)].append(recs)
                got = ratios(recs)
                if not got:
                    sys.exit(f"run {i + 1} ({v}, {m}): no GPU records; is lavapipe installed?")
                runs[(m, v)].append(got)
                print(f"run {i + 1}/{a.runs} ({v}, {m}) done", file=sys.stderr)

    print(f"lavapipe kernel-only over the fast path's, median (range) of {a.runs} runs per Mesa")
    print(f"machine: {machine()}")
    order = lambda k: (a.kernels.split(",").index(k[0]), k[1])
    for m, _ in mesas:
        print(f"\n{m}: {adapters[m]}")
        if len(variants) == 1:
            print(f"{'kernel':<10}{'batch':>9}  {'timestamps':<18}{'submit-wait':<18}{'best of runs':<18}")
        else:
            print(f"{'kernel':<10}{'batch':>9}  " + "".join(f"{v + ', timestamps':<20}{'best':<18}" for v, _, _ in variants))
        keys = sorted({k for v, _, _ in variants for r in runs[(m, v)] for k in r}, key=order)
        for key in keys:
            line = f"{key[0]:<10}{key[1]:>9}  "
            for v, _, _ in variants:
                rs = runs[(m, v)]
                line += f"{spread([r[key][0] for r in rs if key in r]):<{18 if len(variants) == 1 else 20}}"
                if len(variants) == 1:
                    line += f"{spread([r[key][1] for r in rs if key in r]):<18}"
                line += f"{best(rs, key):<18}"
            print(line)
    if len(variants) > 1:
        host_shares(mesas, variants, records, order)
    # The goal: lavapipe at least half of the fast path, kernel-only, from 1e4 up.
    print("\nat least half of the fast path at every batch (the median by timestamps):")
    for m, _ in mesas:
        for v, _, _ in variants:
            rs = runs[(m, v)]
            kernels = sorted({k for r in rs for k, _ in r}, key=a.kernels.split(",").index)
            verdict = []
            for kernel in kernels:
                medians = [statistics.median(x) for x in (
                    [r[key][0] for r in rs if key in r and r[key][0] is not None]
                    for key in sorted({k for r in rs for k in r if k[0] == kernel})) if x]
                verdict.append(f"{kernel} {'yes' if medians and min(medians) >= 0.5 else 'no'}")
            name = m if len(variants) == 1 else f"{m}, {v}"
            print(f"  {name}: {', '.join(verdict)}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({f"{adapters[m]} | {v}": {"ratios": [{f"{k} {b}": x for (k, b), x in r.items()} for r in rs],
                                                 "records": records[(m, v)]}
                       for (m, v), rs in runs.items()}, f, indent=1)


if __name__ == "__main__":
    main()
